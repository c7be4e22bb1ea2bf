"""auvlab.VectorEnv (issue 43 item 4): environments stepped in C++ on native threads with Gymnasium's
vector API. Env i's episodes are exactly an auvlab.Env's given the same seeds and actions, with
Gymnasium's next-step autoreset, whatever the number of threads. Run by ctest (Python.Pytest)."""
import os
import threading
import time

import numpy as np
import pytest

import auvlab
from auvlab.spaces import Box, MultiDiscrete, Tuple

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCENE = os.path.join(ROOT, "scenes", "tracking_9d.yaml")
SHORT = {"episode.max_steps": 9}


def batch_actions(n, steps, seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.integers(0, 5, n), rng.uniform(-1, 1, (n, 4))) for _ in range(steps)]


def single_envs_as_a_vector(n, seed, actions):
    """What a vector env must give: n auvlab.Env stepped one by one, next-step autoreset by hand."""
    envs = [auvlab.Env(SCENE, SHORT) for _ in range(n)]
    first = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(envs)])
    ended = [False] * n
    out = []
    for d, c in actions:
        obs, rew, term, trunc = [], [], [], []
        for i, e in enumerate(envs):
            if ended[i]:
                o, _ = e.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, _ = e.step((int(d[i]), c[i]))
            ended[i] = te or tr
            obs.append(o)
            rew.append(r)
            term.append(te)
            trunc.append(tr)
        out.append((np.stack(obs), np.array(rew), np.array(term), np.array(trunc)))
    return first, out


def vector_run(n, threads, seed, actions):
    v = auvlab.VectorEnv(SCENE, n, SHORT, threads=threads)
    first, _ = v.reset(seed=seed)
    return first, [v.step(a)[:4] for a in actions]


def assert_same_runs(a, b):
    np.testing.assert_array_equal(a[0], b[0])
    assert len(a[1]) == len(b[1])
    for x, y in zip(a[1], b[1]):
        for u, w in zip(x, y):
            np.testing.assert_array_equal(u, w)


@pytest.mark.parametrize("threads", [1, 2])
def test_each_env_of_a_vector_is_an_env_given_the_same_seeds_and_actions_with_next_step_autoreset(threads):
    actions = batch_actions(4, 30)
    got = vector_run(4, threads, 11, actions)
    assert sum(int(s[2].sum() + s[3].sum()) for s in got[1]) >= 8  # several episodes ended and reset
    assert_same_runs(got, single_envs_as_a_vector(4, 11, actions))


def test_the_number_of_threads_does_not_change_a_single_value():
    actions = batch_actions(5, 25, seed=3)
    runs = [vector_run(5, t, 2, actions) for t in (1, 2, 3, 8)]
    for r in runs[1:]:
        assert_same_runs(runs[0], r)


def test_the_step_after_an_episode_ends_resets_it_ignores_its_action_and_says_so_in_infos():
    v = auvlab.VectorEnv(SCENE, 2, {"episode.max_steps": 3})
    v.reset(seed=1)
    for _ in range(3):
        obs, rewards, term, trunc, infos = v.step(v.action_space.sample())
    assert np.all(trunc) and not np.any(infos["_seed"])
    obs, rewards, term, trunc, infos = v.step((np.array([7, 9]), np.full((2, 4), 5.0)))  # ignored: not refused
    assert np.all(infos["_seed"]) and not np.any(term | trunc) and np.all(rewards == 0)
    single = auvlab.Env(SCENE, {"episode.max_steps": 3})
    single.reset(seed=1)
    np.testing.assert_array_equal(obs[0], single.reset()[0])  # env 0's second episode, as an Env draws it


def test_spaces_are_gymnasiums_batched_spaces_and_observations_are_in_them():
    v = auvlab.VectorEnv(SCENE, 3)
    assert v.single_observation_space == Box(0, 1, (9,), np.float32) and v.observation_space == Box(0, 1, (3, 9))
    assert v.action_space == Tuple((MultiDiscrete([5, 5, 5]), Box(-1, 1, (3, 4), np.float32)))
    assert v.metadata["autoreset_mode"] == "NextStep"
    obs, infos = v.reset(seed=[5, 6, 7])
    assert obs in v.observation_space and list(infos["seed"]) == [5, 6, 7]
    v.action_space.seed(1)
    for _ in range(20):
        obs, rewards, term, trunc, _ = v.step(v.action_space.sample())
        assert obs in v.observation_space and rewards.dtype == np.float64 and term.dtype == trunc.dtype == bool
    assert auvlab.VectorEnv(SCENE, 2, float64=True).reset(seed=1)[0].dtype == np.float64


def test_bad_actions_name_the_environment_and_the_parameter_and_clip_clamps():
    v = auvlab.VectorEnv(SCENE, 3)
    v.reset(seed=1)
    c = np.zeros((3, 4))
    c[2, 1] = 1.5
    with pytest.raises(ValueError, match=r"env 2: c\[1\] = 1.5 is outside \[-1, 1\]"):
        v.step((np.array([0, 1, 2]), c))
    with pytest.raises(ValueError, match=r"env 1: maneuver d = 5"):
        v.step((np.array([0, 5, 2]), np.zeros((3, 4))))
    with pytest.raises(ValueError, match=r"c must be a \(3, 4\) array"):
        v.step((np.array([0, 1, 2]), np.zeros((2, 4))))
    with pytest.raises(ValueError, match="d must be 3 maneuver indices"):
        v.step((np.array([0, 1]), np.zeros((3, 4))))
    v.step((np.array([0, 1, 2]), c), clip=True)
    with pytest.raises(ValueError, match="3 environments"):
        v.reset(seed=[1, 2])
    for bad in ({"num_envs": 0}, {"num_envs": 2, "threads": 0}):
        with pytest.raises(ValueError, match="must be at least 1"):
            auvlab.VectorEnv(SCENE, bad["num_envs"], threads=bad.get("threads", 1))


@pytest.mark.parametrize("d", [np.array([1.9, 1.0, 0.0]), np.array([True, True, False]), np.array(["1", "2", "0"]),
                               np.array([np.nan, 0.0, 0.0]), [0, 1.0, 2]])
def test_maneuvers_that_are_not_integers_are_a_type_error_not_cast(d):
    v = auvlab.VectorEnv(SCENE, 3)
    v.reset(seed=1)
    with pytest.raises(TypeError, match="d must be 3 maneuver indices of an integer dtype"):
        v.step((d, np.zeros((3, 4))))
    v.step((np.array([0, 1, 2], dtype=np.uint8), np.zeros((3, 4))))  # any integer dtype, a list of ints too
    v.step(([0, 1, 2], np.zeros((3, 4))))


def test_a_step_before_reset_is_a_value_error_and_actions_options_of_the_wrong_kind_a_type_error():
    v = auvlab.VectorEnv(SCENE, 2)
    with pytest.raises(ValueError, match=r"no episode has begun: call reset\(\) before step\(\)"):
        v.step((np.array([0, 1]), np.zeros((2, 4))))
    with pytest.raises(TypeError, match="options must be a dict or None"):
        v.reset(seed=1, options=[])
    v.reset(seed=1, options={})
    for bad in (np.zeros((2, 5)), (np.array([0, 1]),), None):
        with pytest.raises(TypeError, match=r"actions must be \(d, c\), a tuple or list"):
            v.step(bad)
    with pytest.raises(ValueError, match=r"no episode has begun: call reset\(\) before step\(\)"):
        auvlab.Env(SCENE).step((0, [0, 0, 0, 0]))


def test_a_refused_step_steps_nothing_and_draws_no_seed_for_the_resets_it_would_have_made():
    twins = [auvlab.VectorEnv(SCENE, 2, SHORT) for _ in range(2)]
    d, good = np.array([0, 1]), np.zeros((2, 4))
    for v in twins:
        v.reset(seed=5)  # seeds the environments' generators: the next resets' seeds come from them
        for _ in range(SHORT["episode.max_steps"]):
            v.step((d, good))  # both episodes end at the step limit: the next step resets them
    with pytest.raises(ValueError, match=r"c must be a \(2, 4\) array"):
        twins[0].step((d, np.zeros((3, 4))))  # refused whether an environment steps or resets
    out = [v.step((d, good)) for v in twins]
    assert out[0][4]["_seed"].all() and out[1][4]["_seed"].all()
    np.testing.assert_array_equal(out[0][4]["seed"], out[1][4]["seed"])
    np.testing.assert_array_equal(out[0][0], out[1][0])


def test_the_gil_is_released_while_the_environments_step():
    v = auvlab.VectorEnv(SCENE, 64, {"episode.max_steps": 100000}, threads=1)
    v.reset(seed=1)
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    during = []
    try:
        a = (np.ones(64, np.int64), np.zeros((64, 4)))
        for _ in range(20):
            before = ticks[0]
            v.step(a)
            during.append(ticks[0] - before)
    finally:
        stop.set()
        t.join()
    # a step of 64 environments takes milliseconds; with the GIL held through it (as auvlab.Env.step
    # holds it) the counter never moves inside a step: 0 every time
    assert max(during) > 100, during


@pytest.mark.parametrize("threads", [1, 2])
def test_infos_name_each_steps_termination_as_the_single_env_does_and_none_for_a_reset(threads):
    n, actions = 4, batch_actions(4, 30, seed=5)
    v = auvlab.VectorEnv(SCENE, n, SHORT, threads=threads)
    v.reset(seed=11)
    envs = [auvlab.Env(SCENE, SHORT) for _ in range(n)]
    for i, e in enumerate(envs):
        e.reset(seed=11 + i)
    ended, resets = [False] * n, 0
    for d, c in actions:
        infos = v.step((d, c))[4]
        for i, e in enumerate(envs):
            if ended[i]:
                e.reset()
                assert infos["termination"][i] == "none" and not infos["_termination"][i] and infos["_seed"][i]
                ended[i], resets = False, resets + 1
            else:
                _, _, te, tr, info = e.step((int(d[i]), c[i]))
                assert infos["termination"][i] == info["termination"] and infos["_termination"][i]
                ended[i] = te or tr
    assert resets >= 8


def test_a_steps_arrays_are_its_own_the_next_step_does_not_overwrite_them():
    v = auvlab.VectorEnv(SCENE, 3, SHORT, threads=2)
    v.reset(seed=1)
    first = v.step(v.action_space.sample())
    kept = [np.copy(x) for x in first[:4]]
    for _ in range(3):
        v.step(v.action_space.sample())
    for a, b in zip(first[:4], kept):
        np.testing.assert_array_equal(a, b)
