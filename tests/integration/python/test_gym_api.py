"""auvlab.Env's Gymnasium Env API (issue 43 item 1): reset(*, seed=None, options=None) with np_random
seeded as gymnasium.Env seeds it, float32 observations (float64 on request), render_mode "rgb_array",
close, the context manager, spec, metadata and unwrapped. Run by ctest (Python.Pytest)."""
import inspect
import os

import numpy as np
import pytest

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCENE = os.path.join(ROOT, "scenes", "tracking_9d.yaml")
SHORT = {"episode.max_steps": 40}


def run(env, actions, **reset):
    obs, info = env.reset(**reset)
    observations, rewards = [obs], []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a, clip=True)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return info, observations, rewards


def actions(n=15, seed=0):
    rng = np.random.default_rng(seed)
    return [(int(rng.integers(5)), rng.uniform(-1, 1, 4)) for _ in range(n)]


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_reset_takes_seed_and_options_as_keywords_only_defaulting_to_none():
    params = inspect.signature(auvlab.Env(SCENE).reset).parameters
    assert list(params) == ["seed", "options"]
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY and p.default is None for p in params.values())
    env = auvlab.Env(SCENE)
    obs, info = env.reset()
    assert isinstance(info, dict) and obs in env.observation_space
    env.reset(seed=1, options={})
    env.reset(options=None)
    with pytest.raises(TypeError):
        env.reset(1)


def test_reset_with_options_it_does_not_know_is_a_value_error_and_bad_seeds_are_refused():
    env = auvlab.Env(SCENE)
    with pytest.raises(ValueError, match="no options"):
        env.reset(options={"start": 3})
    with pytest.raises(TypeError, match="options must be a dict"):
        env.reset(options=[1])
    for bad in (-1, 2**64):
        with pytest.raises(ValueError, match=r"seed = .* is not in \[0, 2\*\*64\)"):
            env.reset(seed=bad)
    for bad in (1.5, "1", True):
        with pytest.raises(TypeError, match="seed must be an integer"):
            env.reset(seed=bad)


def test_a_seeded_reset_gives_that_seeds_episode_and_reseeds_np_random():
    env = auvlab.Env(SCENE, SHORT)
    _, info = env.reset(seed=7)
    assert info["seed"] == 7  # the episode's seed is the one given: `auvlab run` episodes replay
    state = env.np_random.bit_generator.state
    assert state == np.random.Generator(np.random.PCG64(np.random.SeedSequence(7))).bit_generator.state
    env.reset(seed=8)
    assert env.np_random.bit_generator.state != state
    env.reset(seed=7)
    assert env.np_random.bit_generator.state == state and env.np_random_seed == 7


def test_a_reset_without_a_seed_draws_the_episodes_seed_from_np_random():
    env = auvlab.Env(SCENE, SHORT)
    env.reset(seed=5)
    expected = int(np.random.Generator(np.random.PCG64(np.random.SeedSequence(5))).integers(
        0, 2**64, dtype=np.uint64))
    _, info = env.reset()
    assert info["seed"] == expected
    # ...so seed, then no seed, is one reproducible sequence of episodes
    first = [env.reset(seed=5)[1]["seed"]] + [env.reset()[1]["seed"] for _ in range(3)]
    second = [env.reset(seed=5)[1]["seed"]] + [env.reset()[1]["seed"] for _ in range(3)]
    assert first == second and len(set(first)) == 4


def test_the_first_reset_without_a_seed_seeds_np_random_from_entropy():
    a, b = auvlab.Env(SCENE), auvlab.Env(SCENE)
    assert a.reset()[1]["seed"] != b.reset()[1]["seed"]
    assert isinstance(a.np_random, np.random.Generator) and a.np_random_seed is not None


def test_np_random_can_be_assigned_a_generator_as_in_gymnasium():
    env = auvlab.Env(SCENE)
    env.np_random = np.random.default_rng(3)
    assert env.np_random_seed == -1
    seed = env.reset()[1]["seed"]
    assert seed == int(np.random.default_rng(3).integers(0, 2**64, dtype=np.uint64))
    with pytest.raises(TypeError):
        env.np_random = 3


def test_same_seed_and_actions_same_episode():
    a, b = auvlab.Env(SCENE, SHORT), auvlab.Env(SCENE, SHORT)
    acts = actions()
    _, obs_a, rewards_a = run(a, acts, seed=11)
    _, obs_b, rewards_b = run(b, acts, seed=11)
    assert_same(obs_a, obs_b)
    assert rewards_a == rewards_b


def test_observations_are_float32_by_default_and_float64_on_request():
    f32 = auvlab.Env(SCENE, SHORT)
    f64 = auvlab.Env(SCENE, SHORT, float64=True)
    assert f32.observation_space.dtype == np.float32 and f64.observation_space.dtype == np.float64
    acts = actions()
    _, o32, r32 = run(f32, acts, seed=4)
    _, o64, r64 = run(f64, acts, seed=4)
    assert len(o32) == len(o64) > 1
    for x, y in zip(o32, o64):
        assert x.dtype == np.float32 and y.dtype == np.float64
        np.testing.assert_array_equal(x, y.astype(np.float32))  # the same values, rounded once
        assert x in f32.observation_space and y in f64.observation_space
    assert r32 == r64 and all(type(r) is float for r in r32)  # rewards are Python floats either way


def test_metadata_spec_unwrapped_and_render_mode():
    env = auvlab.Env(SCENE)
    assert env.metadata["render_modes"] == ["rgb_array", "human"] and env.metadata["render_fps"] > 0
    assert env.spec is None and env.unwrapped is env and env.render_mode is None
    assert auvlab.Env(SCENE, render_mode="rgb_array").render_mode == "rgb_array"
    with pytest.raises(ValueError, match="render_mode"):
        auvlab.Env(SCENE, render_mode="ansi")


def test_render_fps_is_one_frame_per_decision_step_of_the_scene():
    assert auvlab.Env(SCENE).metadata["render_fps"] == 2.0  # episode.dt_s 0.5
    fast = auvlab.Env(SCENE, {"episode.dt_s": 0.25})
    assert fast.metadata["render_fps"] == 4.0 and auvlab.Env.metadata["render_fps"] == 2.0


def test_render_without_a_render_mode_warns_and_returns_none():
    env = auvlab.Env(SCENE)
    env.reset(seed=1)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_render_rgb_array_is_a_top_down_uint8_picture_of_the_episode_so_far():
    env = auvlab.Env(os.path.join(ROOT, "scenes", "tracking_dense.yaml"), SHORT, render_mode="rgb_array")
    env.reset(seed=2)
    first = env.render()
    assert isinstance(first, np.ndarray) and first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    for _ in range(20):
        if env.step((0, [1.0, 0.0, 0.0, 0.0]))[2]:
            break
    later = env.render()
    assert later.shape == first.shape and not np.array_equal(first, later)  # the track grew
    colours = {tuple(c) for c in later.reshape(-1, 3)}
    from auvlab import _render
    for part in (_render.OBSTACLE, _render.TRACK, _render.VEHICLE, _render.TARGET):
        assert tuple(part) in colours, part
    env.reset(seed=2)
    np.testing.assert_array_equal(env.render(), first)  # a reset starts the picture again


def test_close_is_idempotent_and_an_env_is_a_context_manager():
    with auvlab.Env(SCENE, render_mode="rgb_array") as env:
        env.reset(seed=1)
        env.render()
    env.close()
    env.close()
    env.reset(seed=1)  # it holds no resources: still usable after close, as Gymnasium allows
    assert env.render().dtype == np.uint8
