"""Pickling an auvlab.Env (issue 43 item 5): it pickles as its scene file, overrides, options and seed
state, so the copy's next reset(seed=s)/step sequence, and its next reset() without a seed, equal the
original's; a process started with multiprocessing's spawn context can build and step it. Run by ctest
(Python.Pytest)."""
import multiprocessing
import os
import pickle

import numpy as np
import pytest

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCENE = os.path.join(ROOT, "scenes", "tracking_18d.yaml")
OVERRIDES = {"episode.max_steps": 25, "targets.count": 2}
ACTIONS = [(i % 5, np.array([0.6, -0.3, 0.2 * (i % 3), 0.0])) for i in range(40)]


def episode(env, **reset):
    obs, info = env.reset(**reset)
    out = [(obs, info["seed"])]
    for a in ACTIONS:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info["termination"]))
        if terminated or truncated:
            break
    return out


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:] == y[1:]


def test_a_pickled_env_gives_the_same_seeded_episode():
    env = auvlab.Env(SCENE, OVERRIDES, float64=True)
    copy = pickle.loads(pickle.dumps(env))
    assert isinstance(copy, auvlab.Env) and copy is not env
    assert copy.observation_space == env.observation_space and copy.observation_space.dtype == np.float64
    assert_same(episode(copy, seed=9), episode(env, seed=9))
    assert len(episode(env, seed=9)) <= 26  # the overrides came along


def test_a_pickled_env_carries_the_seed_state_of_np_random():
    env = auvlab.Env(SCENE, OVERRIDES)
    env.reset(seed=3)
    env.reset()  # np_random has moved on from seed 3
    copy = pickle.loads(pickle.dumps(env))
    assert copy.np_random.bit_generator.state == env.np_random.bit_generator.state
    assert copy.np_random_seed == env.np_random_seed == 3
    assert_same(episode(copy), episode(env))  # the next unseeded episode too


def test_a_pickled_env_before_any_reset_seeds_from_entropy_as_a_new_one_does():
    env = auvlab.Env(SCENE, OVERRIDES)
    copy = pickle.loads(pickle.dumps(env))
    assert copy._np_random is None


def test_render_mode_and_a_relative_scene_path_survive_pickling(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    env = auvlab.Env("scenes/tracking_18d.yaml", OVERRIDES, render_mode="rgb_array")
    monkeypatch.chdir(tmp_path)  # the scene file is kept as an absolute path
    copy = pickle.loads(pickle.dumps(env))
    assert copy.render_mode == "rgb_array"
    copy.reset(seed=1)
    env.reset(seed=1)
    np.testing.assert_array_equal(copy.render(), env.render())


def test_a_pickled_env_starts_mid_episode_as_before_its_first_reset():
    env = auvlab.Env(SCENE, OVERRIDES)
    env.reset(seed=1)
    env.step(ACTIONS[0])
    copy = pickle.loads(pickle.dumps(env))
    assert copy.record()["steps"] == 0
    with pytest.raises(ValueError, match="reset"):
        copy.step(ACTIONS[0])  # the episode's state is not pickled: reset first (docs/python.md)


def child(conn):
    env = conn.recv()
    conn.send(episode(env, seed=9))
    conn.close()


def test_a_process_started_with_spawn_builds_and_steps_a_pickled_env():
    ctx = multiprocessing.get_context("spawn")
    parent, child_end = ctx.Pipe()
    proc = ctx.Process(target=child, args=(child_end,))
    proc.start()
    env = auvlab.Env(SCENE, OVERRIDES)
    parent.send(env)
    got = parent.recv() if parent.poll(120) else None
    proc.join(60)
    assert proc.exitcode == 0 and got is not None
    assert_same(got, episode(env, seed=9))


def test_a_spawn_pool_maps_over_pickled_envs():
    envs = [auvlab.Env(SCENE, OVERRIDES) for _ in range(2)]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        got = pool.map(_seeded_first_obs, [(e, s) for e, s in zip(envs, (4, 5))])
    for (e, s), obs in zip(zip(envs, (4, 5)), got):
        np.testing.assert_array_equal(obs, e.reset(seed=s)[0])


def _seeded_first_obs(args):
    env, seed = args
    return env.reset(seed=seed)[0]
