"""auvlab.spaces (issue 43 item 2): Box, Discrete and Tuple with Gymnasium's semantics, the env's spaces,
every observation of whole episodes of every preset scene inside observation_space, and the action
space's bounds enforced by step. Run by ctest (Python.Pytest)."""
import os

import numpy as np
import pytest

import auvlab
from auvlab.spaces import Box, Discrete, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
PRESETS = ["tracking_9d", "tracking_18d", "tracking_27d", "tracking_36d"]


def scene(name):
    return os.path.join(ROOT, "scenes", name + ".yaml")


def test_box_holds_its_bounds_shape_and_dtype_and_reads_as_gymnasiums_repr():
    box = Box(-1.0, 1.0, (4,), np.float32)
    assert box.shape == (4,) and box.dtype == np.float32
    np.testing.assert_array_equal(box.low, -np.ones(4, np.float32))
    np.testing.assert_array_equal(box.high, np.ones(4, np.float32))
    assert box.low.dtype == box.high.dtype == np.float32
    assert repr(box) == "Box(-1.0, 1.0, (4,), float32)"
    assert repr(Box(np.array([0.0, -2.0]), np.array([1.0, 2.0]))) == "Box([ 0. -2.], [1. 2.], (2,), float32)"
    with pytest.raises(ValueError):
        Box(1.0, -1.0, (2,))


def test_box_contains_arrays_of_its_shape_inside_its_bounds_whose_dtype_casts_to_its_own():
    box = Box(-1.0, 1.0, (4,), np.float32)
    assert box.contains(np.zeros(4, np.float32)) and np.zeros(4, np.float32) in box
    assert box.contains([1, -1, 0.5, 0])  # a list is converted to the box's dtype
    assert not box.contains(np.zeros(4, np.float64))  # float64 does not cast safely to float32
    assert not box.contains(np.zeros(3, np.float32))
    assert not box.contains(np.array([0, 0, 1.5, 0], np.float32))
    assert not box.contains(np.array([0, 0, np.nan, 0], np.float32))
    assert not box.contains("abcd") and not box.contains(None)


def test_discrete_holds_n_and_contains_integers_in_range_only():
    d = Discrete(5)
    assert d.n == 5 and d.shape == () and d.dtype == np.int64 and repr(d) == "Discrete(5)"
    assert all(d.contains(i) for i in range(5)) and d.contains(np.int32(4)) and d.contains(np.array(2))
    for bad in (-1, 5, 1.0, np.float64(2), "1", None, np.array([1]), True):
        assert not d.contains(bad), bad  # bools too: Env.step refuses them (a departure from Gymnasium)
    assert repr(Discrete(3, start=2)) == "Discrete(3, start=2)" and Discrete(3, start=2).contains(4)


def test_tuple_is_the_product_and_reads_as_gymnasiums_repr():
    t = Tuple((Discrete(5), Box(-1, 1, (4,), np.float32)))
    assert repr(t) == "Tuple(Discrete(5), Box(-1.0, 1.0, (4,), float32))"
    assert len(t) == 2 and t[0] == Discrete(5) and t.shape is None and t.dtype is None
    assert t.contains((1, np.zeros(4, np.float32))) and t.contains([1, np.zeros(4, np.float32)])
    assert not t.contains((5, np.zeros(4, np.float32))) and not t.contains((1,)) and not t.contains(1)


def test_equality_compares_kind_bounds_shape_and_dtype():
    assert Box(-1, 1, (4,)) == Box(-1.0, 1.0, (4,), np.float32)
    assert Box(-1, 1, (4,)) != Box(-1, 1, (4,), np.float64)
    assert Box(-1, 1, (4,)) != Box(-1, 2, (4,)) and Box(-1, 1, (4,)) != Box(-1, 1, (3,))
    assert Discrete(5) == Discrete(5) and Discrete(5) != Discrete(4) and Discrete(5) != Box(0, 4, ())
    assert Tuple((Discrete(5), Box(-1, 1, (4,)))) == Tuple([Discrete(5), Box(-1, 1, (4,))])


@pytest.mark.parametrize("space", [Box(-1, 1, (4,), np.float32), Box(-3, 7, (2, 3), np.float64),
                                   Box(0, 9, (5,), np.int64), Discrete(5), Discrete(3, start=-1),
                                   Tuple((Discrete(5), Box(-1, 1, (4,), np.float32)))], ids=repr)
def test_samples_are_members_and_seed_makes_them_reproducible(space):
    space.seed(3)
    first = [space.sample() for _ in range(50)]
    assert all(space.contains(x) for x in first)
    space.seed(3)
    again = [space.sample() for _ in range(50)]
    for x, y in zip(first, again):
        if isinstance(x, tuple):
            assert x[0] == y[0]
            np.testing.assert_array_equal(x[1], y[1])
        else:
            np.testing.assert_array_equal(x, y)


def test_seed_returns_the_seeds_used_as_gymnasium_1_does():
    assert Discrete(5).seed(7) == 7
    t = Tuple((Discrete(5), Box(-1, 1, (4,))))
    seeds = t.seed(7)
    assert seeds[0] == 7 and len(seeds) == 3
    assert t.seed([1, 2]) == [1, 2]
    assert len(t.seed()) == 2
    with pytest.raises(ValueError):
        Discrete(5).seed(-1)


def test_the_envs_spaces_are_a_box_of_the_observation_and_the_hybrid_action_tuple():
    env = auvlab.Env(scene("tracking_18d"))
    assert env.observation_space == Box(0.0, 1.0, (18,), np.float32)
    assert env.action_space == Tuple((Discrete(5), Box(-1.0, 1.0, (4,), np.float32)))
    assert auvlab.Env(scene("tracking_18d"), float64=True).observation_space == Box(0.0, 1.0, (18,), np.float64)
    assert auvlab.Env(scene("tracking_9d")).action_space is not env.action_space  # each env seeds its own


@pytest.mark.parametrize("float64", [False, True], ids=["float32", "float64"])
@pytest.mark.parametrize("preset", PRESETS)
def test_every_observation_of_whole_episodes_of_every_preset_is_in_observation_space(preset, float64):
    env = auvlab.Env(scene(preset), {"episode.max_steps": 60}, float64=float64)
    env.action_space.seed(1)
    space = env.observation_space
    assert space.shape == (int(preset.split("_")[1][:-1]),)
    endings = set()
    for episode in range(3):
        obs, _ = env.reset(seed=episode)
        assert space.contains(obs), (preset, episode, 0)
        step, done = 0, False
        while not done:
            obs, _, terminated, truncated, info = env.step(env.action_space.sample())
            step += 1
            assert space.contains(obs), (preset, episode, step, obs)
            done = terminated or truncated
        endings.add(info["termination"])
    assert endings <= {"success", "collision", "out_of_bounds", "step_limit"}


def test_every_sampled_action_is_accepted_by_step():
    env = auvlab.Env(scene("tracking_9d"), {"episode.max_steps": 30})
    env.action_space.seed(5)
    env.reset(seed=1)
    for _ in range(30):
        a = env.action_space.sample()
        assert a in env.action_space
        if any(env.step(a)[2:4]):
            env.reset(seed=1)


@pytest.mark.parametrize("c,k", [([0, 1.01, 0, 0], 1), ([0, 0, 0, -np.inf], 3), ([np.nan, 0, 0, 0], 0)])
def test_an_action_outside_the_action_space_is_a_value_error_naming_the_parameter(c, k):
    env = auvlab.Env(scene("tracking_9d"))
    env.reset(seed=1)
    assert (1, np.array(c, np.float32)) not in env.action_space
    with pytest.raises(ValueError, match=rf"c\[{k}\] = "):
        env.step((1, c))
    if not np.isnan(c[k]):
        env.step((1, c), clip=True)  # clamped only when the caller says so
    with pytest.raises(ValueError, match="maneuver d = 5"):
        env.step((5, [0, 0, 0, 0]))
