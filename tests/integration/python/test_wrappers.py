"""auvlab.wrappers: the hybrid action as one Discrete choice or one flat Box, on auvlab.Env and on
auvlab.VectorEnv; a wrapped env's episodes are the raw env's given the decoded actions. Run by ctest
(Python.Pytest)."""
import os

import numpy as np
import pytest

import auvlab
from auvlab.wrappers import DQN_TABLE, DiscreteActions, FlatActions, flat_to_hybrid

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCENE = os.path.join(ROOT, "scenes", "tracking_9d.yaml")
SHORT = {"episode.max_steps": 30}


def test_the_discrete_table_is_the_dqn_plugins_thirteen_hybrid_actions():
    assert len(DQN_TABLE) == 13
    assert [d for d, _ in DQN_TABLE] == [0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 4]
    assert DQN_TABLE[1][1].tolist() == [0.5, 0.0, 0.0, 0.0] and DQN_TABLE[5][1].tolist() == [0.0, 1.0, 0.0, 0.0]
    assert all(np.count_nonzero(c) <= 1 for _, c in DQN_TABLE)


def test_a_discretized_env_steps_exactly_as_the_raw_env_given_the_table_entry():
    wrapped, raw = DiscreteActions(auvlab.Env(SCENE, SHORT)), auvlab.Env(SCENE, SHORT)
    assert wrapped.action_space == auvlab.spaces.Discrete(13)
    assert wrapped.observation_space == raw.observation_space
    o1, _ = wrapped.reset(seed=4)
    o2, _ = raw.reset(seed=4)
    rng = np.random.default_rng(0)
    done = False
    while not done:
        i = int(rng.integers(13))
        o1, r1, t1, u1, _ = wrapped.step(i)
        o2, r2, t2, u2, _ = raw.step(DQN_TABLE[i])
        assert np.array_equal(o1, o2) and r1 == r2 and (t1, u1) == (t2, u2)
        done = t1 or u1
    assert wrapped.unwrapped is wrapped.env


@pytest.mark.parametrize("bad", [13, -1, 2.0, [1, 2], "3"])
def test_a_discrete_action_outside_the_table_is_a_value_error(bad):
    env = DiscreteActions(auvlab.Env(SCENE, SHORT))
    env.reset(seed=1)
    with pytest.raises(ValueError, match="DiscreteActions"):
        env.step(bad)


def test_a_table_entry_that_is_no_hybrid_action_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"table\[1\]"):
        DiscreteActions(auvlab.Env(SCENE, SHORT), table=[(0, [1, 0, 0, 0]), (5, [0, 0, 0, 0])])
    with pytest.raises(ValueError, match=r"table\[0\]"):
        DiscreteActions(auvlab.Env(SCENE, SHORT), table=[(0, [1.5, 0, 0, 0])])


def test_a_discretized_vector_env_takes_one_index_per_env_and_matches_the_raw_vector_env():
    n = 4
    wrapped = DiscreteActions(auvlab.VectorEnv(SCENE, n, SHORT, threads=2))
    raw = auvlab.VectorEnv(SCENE, n, SHORT, threads=2)
    assert wrapped.single_action_space == auvlab.spaces.Discrete(13)
    assert wrapped.action_space == auvlab.spaces.MultiDiscrete([13] * n)
    o1, _ = wrapped.reset(seed=7)
    o2, _ = raw.reset(seed=7)
    rng = np.random.default_rng(1)
    for _ in range(40):  # past the 30-step episodes: the autoresets too
        idx = rng.integers(0, 13, n)
        d = np.array([DQN_TABLE[i][0] for i in idx])
        c = np.stack([DQN_TABLE[i][1] for i in idx])
        s1, s2 = wrapped.step(idx), raw.step((d, c))
        for a, b in zip(s1[:4], s2[:4]):
            assert np.array_equal(a, b)
    with pytest.raises(ValueError, match="an array of 4 integers"):
        wrapped.step(np.zeros(3, np.int64))


def test_the_flat_action_decodes_the_argmax_maneuver_first_of_ties_and_the_last_four_parameters():
    d, c = flat_to_hybrid([0.1, 0.9, 0.9, -1, 0, 0.5, -0.5, 0.25, 1.0])
    assert d == 1 and c.tolist() == [0.5, -0.5, 0.25, 1.0]
    d, c = flat_to_hybrid(np.array([[1, 0, 0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 1, 1, 1, 1]]), shape=(2, 9))
    assert d.tolist() == [0, 4] and c.shape == (2, 4)
    with pytest.raises(ValueError, match="shape"):
        flat_to_hybrid(np.zeros(8))
    with pytest.raises(ValueError, match="NaN"):
        flat_to_hybrid([np.nan] + [0.0] * 8)


def test_a_flat_env_steps_as_the_raw_env_and_keeps_the_parameter_bounds_and_clip():
    wrapped, raw = FlatActions(auvlab.Env(SCENE, SHORT)), auvlab.Env(SCENE, SHORT)
    assert wrapped.action_space == auvlab.spaces.Box(-1.0, 1.0, (9,), np.float32)
    wrapped.reset(seed=2)
    raw.reset(seed=2)
    wrapped.action_space.seed(3)
    for _ in range(10):
        a = wrapped.action_space.sample()
        assert a in wrapped.action_space
        s1, s2 = wrapped.step(a), raw.step(flat_to_hybrid(a))
        assert np.array_equal(s1[0], s2[0]) and s1[1] == s2[1]
    too_far = np.zeros(9, np.float32)
    too_far[6] = 1.5
    with pytest.raises(ValueError, match=r"c\[1\]|parameter"):
        wrapped.step(too_far)
    wrapped.step(too_far, clip=True)  # clamped, as auvlab.Env.step(..., clip=True)


def test_a_flat_vector_env_takes_an_n_by_9_array():
    envs = FlatActions(auvlab.VectorEnv(SCENE, 3, SHORT))
    assert envs.action_space.shape == (3, 9) and envs.single_action_space.shape == (9,)
    envs.reset(seed=1)
    obs, rewards, *_ = envs.step(np.zeros((3, 9), np.float32))
    assert obs.shape == (3, 9) and rewards.shape == (3,)


def test_a_wrapper_forwards_what_it_does_not_define_and_closes_the_env():
    env = auvlab.Env(SCENE, SHORT)
    with DiscreteActions(env) as wrapped:
        assert wrapped.observation_names == env.observation_names
        wrapped.reset(seed=1)
        assert wrapped.np_random is env.np_random
        assert wrapped.unwrapped is env
        assert "DiscreteActions" in repr(wrapped)
    with pytest.raises(AttributeError):
        wrapped.no_such_attribute
