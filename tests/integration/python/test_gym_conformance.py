"""The rules of gymnasium.utils.env_checker.check_env (with its passive checker), written as auvlab's own
tests (issue 43 item 3): gymnasium is not installable on these machines, so conformance is checked here,
rule by rule, on every preset scene. Each test names the check_env step it stands for. Run by ctest
(Python.Pytest)."""
import inspect
import os
import tempfile
from copy import deepcopy

import numpy as np
import pytest

import auvlab
from auvlab import spaces

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCENES = ["tracking_9d", "tracking_18d", "tracking_27d", "tracking_36d", "default"]
SHORT = {"episode.max_steps": 30}


def make(name, **options):
    return auvlab.Env(os.path.join(ROOT, "scenes", name + ".yaml"), SHORT, **options)


@pytest.fixture(scope="module", params=SCENES + ["tracking_18d-float64"])
def env(request):
    name, _, kind = request.param.partition("-")
    e = make(name, float64=kind == "float64")
    yield e
    e.close()


def data_equivalence(a, b, exact=False):
    """As gymnasium.utils.env_checker.data_equivalence: same types, dicts by keys, sequences by items,
    arrays by shape, dtype and (close) values, anything else by ==."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(data_equivalence(a[k], b[k], exact) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(data_equivalence(x, y, exact) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        return bool(np.all(a == b)) if exact else bool(np.allclose(a, b, rtol=1e-5, atol=1e-5))
    return a == b


def check_obs(obs, space):
    """The passive checker's check_obs for a Box: a numpy array of the space's dtype, inside the space."""
    assert isinstance(obs, np.ndarray), type(obs)
    assert obs.dtype == space.dtype, (obs.dtype, space.dtype)
    assert obs in space


# check_env: "The environment must specify an action space" / check_action_space / check_space_limit
def test_the_action_space_is_a_space_whose_box_is_normalised_and_whose_discrete_is_nonempty(env):
    space = env.action_space
    assert isinstance(space, spaces.Space) and isinstance(space, spaces.Tuple) and len(space.spaces) > 0
    d, c = space.spaces
    assert isinstance(d, spaces.Discrete) and d.n > 0 and d.shape == ()
    assert isinstance(c, spaces.Box) and c.low.shape == c.high.shape == c.shape == (4,)
    assert np.all(c.low < c.high)  # no equal bounds, none inverted
    assert np.all(np.isfinite(c.low)) and np.all(np.isfinite(c.high))
    assert np.all(c.low == -1) and np.all(c.high == 1)  # symmetric and normalised, as check_env recommends


# check_observation_space / check_space_limit / _check_box_observation_space
def test_the_observation_space_is_a_finite_one_dimensional_box(env):
    space = env.observation_space
    assert isinstance(space, spaces.Box)
    assert len(space.shape) == 1 and space.low.shape == space.high.shape == space.shape
    assert np.all(space.low < space.high)
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))


# check_seed_deprecation / check_reset_return_info_deprecation
def test_there_is_no_deprecated_seed_method_and_no_return_info_argument(env):
    assert not callable(getattr(env, "seed", None))
    assert "return_info" not in inspect.signature(env.reset).parameters


# env_reset_passive_checker: the signature
def test_reset_takes_seed_defaulting_to_none_and_options(env):
    params = inspect.signature(env.reset).parameters
    assert "seed" in params and params["seed"].default is None
    assert "options" in params


# check_reset_return_type / env_reset_passive_checker
def test_reset_returns_an_observation_in_the_space_and_an_info_dict(env):
    result = env.reset()
    assert isinstance(result, tuple) and len(result) == 2
    obs, info = result
    check_obs(obs, env.observation_space)
    assert isinstance(info, dict)


# check_reset_seed_determinism
def test_reset_with_a_seed_is_deterministic_and_reseeds_np_random(env):
    obs_1, _ = env.reset(seed=123)
    assert obs_1 in env.observation_space
    assert env.unwrapped._np_random is not None
    rng_1 = deepcopy(env.unwrapped._np_random)
    obs_2, _ = env.reset()
    assert obs_2 in env.observation_space
    obs_3, _ = env.reset(seed=123)
    assert obs_3 in env.observation_space
    rng_3 = deepcopy(env.unwrapped._np_random)
    obs_4, _ = env.reset()
    assert obs_4 in env.observation_space
    # check_env asks this of an env whose spec says it is deterministic; auvlab's always is, exactly
    assert data_equivalence(obs_1, obs_3, exact=True)
    assert data_equivalence(obs_2, obs_4, exact=True)
    assert rng_1.bit_generator.state == rng_3.bit_generator.state
    obs_5, _ = env.reset(seed=456)
    assert obs_5 in env.observation_space
    assert env.unwrapped._np_random.bit_generator.state != rng_1.bit_generator.state


# check_reset_options
def test_reset_accepts_empty_options(env):
    obs, info = env.reset(options={})
    assert obs in env.observation_space and isinstance(info, dict)


# env_step_passive_checker
def test_step_returns_five_values_of_gymnasiums_types(env):
    env.reset(seed=1)
    result = env.step(env.action_space.sample())
    assert isinstance(result, tuple) and len(result) == 5
    obs, reward, terminated, truncated, info = result
    assert isinstance(terminated, (bool, np.bool_)) and isinstance(truncated, (bool, np.bool_))
    check_obs(obs, env.observation_space)
    assert np.issubdtype(type(reward), np.floating) or np.issubdtype(type(reward), np.integer)
    assert np.isfinite(reward)
    assert isinstance(info, dict)


# check_step_determinism
def test_a_step_after_a_seeded_reset_is_deterministic(env):
    env.action_space.seed(123)
    action = env.action_space.sample()
    env.reset(seed=123)
    obs_0, rew_0, term_0, trunc_0, info_0 = env.step(action)
    rng = deepcopy(env.unwrapped._np_random)
    env.reset(seed=123)
    obs_1, rew_1, term_1, trunc_1, info_1 = env.step(action)
    assert env.unwrapped._np_random.bit_generator.state == rng.bit_generator.state
    assert data_equivalence(obs_0, obs_1, exact=True)
    assert data_equivalence(rew_0, rew_1, exact=True)
    assert data_equivalence(term_0, term_1, exact=True)
    assert trunc_0 is False and trunc_1 is False  # "truncates after 1 step, something has gone very wrong"
    assert data_equivalence(info_0, info_1, exact=True)


# the determinism check_env makes of one step, over a whole episode
def test_whole_seeded_episodes_are_deterministic(env):
    def episode():
        env.action_space.seed(7)
        out = [env.reset(seed=7)]
        while True:
            out.append(env.step(env.action_space.sample()))
            if out[-1][2] or out[-1][3]:
                return out
    assert data_equivalence(episode(), episode(), exact=True)


# env_render_passive_checker: the metadata
def test_metadata_declares_the_render_modes_and_fps_and_render_mode_is_one_of_them(env):
    modes = env.metadata.get("render_modes")
    assert isinstance(modes, (list, tuple)) and all(isinstance(m, str) for m in modes)
    fps = env.metadata.get("render_fps")
    assert isinstance(fps, (int, float)) and fps > 0
    assert env.render_mode is None or env.render_mode in modes


# check_env's render check: each declared mode, on a new env, reset, rendered, closed
@pytest.mark.parametrize("name", SCENES)
def test_every_declared_render_mode_renders_what_gymnasium_expects(name, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # where "human" writes its page
    for mode in make(name).metadata["render_modes"]:
        new_env = make(name, render_mode=mode)
        new_env.reset()
        out = new_env.render()
        if mode == "rgb_array":
            assert isinstance(out, np.ndarray) and out.dtype == np.uint8 and out.ndim == 3 and out.shape[2] == 3
        elif mode == "human":
            assert out is None
        new_env.close()


# check_env's close check
def test_close_on_a_closed_env_is_allowed(env):
    new_env = make("tracking_9d")
    new_env.close()
    new_env.close()
    env.close()
    env.close()


# check_env: "The environment is different from the unwrapped version"
def test_unwrapped_is_the_env_itself(env):
    assert env.unwrapped is env


# spaces: sample() is in contains(), for both of the env's spaces, seeded or not
def test_samples_of_the_envs_spaces_are_in_them(env):
    for space in (env.action_space, env.observation_space):
        for seed in (None, 0, 1):
            if seed is not None:
                space.seed(seed)
            for _ in range(20):
                assert space.contains(space.sample())
