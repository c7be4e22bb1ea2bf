"""The Python module (python/auvlab): Gymnasium's reset/step semantics on the C++ environment, seeded
episodes equal to `auvlab run`'s episode for episode, the agents, and a checkpointed learner's greedy
action equal to `auvlab run --checkpoint`'s. Run by ctest (Python.Pytest) with PYTHONPATH on the build's
python/ folder and AUVLAB_BINARY naming the built `auvlab`."""
import csv
import os
import subprocess

import numpy as np
import pytest

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BINARY = os.environ.get("AUVLAB_BINARY", os.path.join(ROOT, "build", "bin", "auvlab"))


def scene(name):
    return os.path.join(ROOT, "scenes", name + ".yaml")


def auvlab_run(*args):
    subprocess.run([BINARY, *args], check=True, capture_output=True, text=True)


def episodes_csv(run_dir):
    with open(os.path.join(run_dir, "episodes.csv")) as f:
        return list(csv.DictReader(f))


def test_reset_and_step_follow_gymnasium_semantics():
    env = auvlab.Env(scene("tracking_18d"), overrides={"episode.max_steps": 50})
    space = env.observation_space
    assert space.shape == (18,) and len(env.observation_names) == 18
    assert env.action_space[0].n == len(auvlab.Env.maneuvers) == 5
    obs, info = env.reset(seed=3)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == (18,)
    assert info["seed"] == 3
    rng = np.random.default_rng(0)
    steps, truncated = 0, False
    while True:
        obs, reward, terminated, truncated, info = env.step((int(rng.integers(5)), rng.uniform(-1, 1, 4)))
        steps += 1
        assert obs.shape == (18,) and np.all(obs >= -1.0) and np.all(obs <= 1.0)
        terms = info["reward_terms"]
        assert reward == pytest.approx(terms["distance"] + terms["goal"] + terms["collision"] + terms["boundary"])
        assert info["step"] == steps
        if terminated or truncated:
            break
    # A step limit is a truncation, not a termination (Gymnasium's distinction).
    assert truncated == (info["termination"] == "step_limit")
    assert steps <= 50
    with pytest.raises(ValueError, match="reset"):
        env.step((0, [0, 0, 0, 0]))


def test_bad_actions_and_bad_scenes_raise():
    env = auvlab.Env(scene("learning_basic"))
    env.reset(seed=1)
    with pytest.raises(ValueError, match="maneuver"):
        env.step((7, [0, 0, 0, 0]))
    with pytest.raises(ValueError, match="4 parameters"):
        env.step((0, [0, 0]))
    with pytest.raises(auvlab.ConfigError, match="unknown key"):
        auvlab.Env(scene("learning_basic"), overrides={"episode.max_stepz": 3})


@pytest.mark.parametrize("overrides,message", [
    ({"episode.max_steps": -3}, r"^overrides\['episode.max_steps'\] = -3: 'episode.max_steps' = -3 is out of range"),
    ({"episode.max_steps": "abc"}, r"^overrides\['episode.max_steps'\] = 'abc': .* must be a number"),
    ({"targets.count": 2, "episode.max_stepz": 3}, r"^overrides\['episode.max_stepz'\] = 3: unknown key"),
])
def test_a_bad_override_is_a_config_error_in_pythons_words_not_the_command_lines(overrides, message):
    with pytest.raises(auvlab.ConfigError, match=message) as e:
        auvlab.Env(scene("learning_basic"), overrides=overrides)
    assert "--set" not in str(e.value)


def test_same_seed_same_observations():
    a, b = auvlab.Env(scene("tracking_9d")), auvlab.Env(scene("tracking_9d"))
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    for _ in range(30):
        ra = a.step((1, [0.3, -0.2, 0.5, 0.0]))
        rb = b.step((1, [0.3, -0.2, 0.5, 0.0]))
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1] == rb[1]


@pytest.mark.parametrize("agent", ["greedy", "random", "rrtconnect"])
def test_seeded_episodes_equal_auvlab_run(tmp_path, agent):
    episodes = 3
    auvlab_run("run", scene("tracking_9d"), "--agent", agent, "--episodes", str(episodes), "--seed", "7",
               "--out", str(tmp_path / "run"), "--no-trajectories", "--quiet")
    rows = episodes_csv(tmp_path / "run")
    env = auvlab.Env(scene("tracking_9d"))
    policy = auvlab.Agent(agent, env)
    for i in range(episodes):
        rec = auvlab.run_episode(env, policy, 7, i)
        row = rows[i]
        assert rec["steps"] == int(row["steps"]), (agent, i)
        assert f"{rec['return']:.6f}" == row["return"], (agent, i)
        assert rec["termination"] == row["termination"], (agent, i)
        assert rec["targets_captured"] == int(row["targets_captured"]), (agent, i)


def test_a_checkpointed_learner_acts_as_auvlab_run_evaluates_it(tmp_path):
    basic = scene("learning_basic")
    sets = ["--set", "episode.max_steps=60", "--set", "agent.params.warmup_steps=60",
            "--set", "agent.params.batch_size=16"]
    auvlab_run("train", basic, "--agent", "dqn", "--episodes", "4", "--seed", "2", "--out",
               str(tmp_path / "train"), "--quiet", *sets)
    checkpoints = str(tmp_path / "train" / "checkpoints")
    auvlab_run("run", basic, "--agent", "dqn", "--checkpoint", checkpoints, "--episodes", "2", "--seed", "5",
               "--out", str(tmp_path / "eval"), "--no-trajectories", "--quiet", *sets)
    rows = episodes_csv(tmp_path / "eval")
    env = auvlab.Env(basic, overrides={"episode.max_steps": 60})
    learner = auvlab.Agent("dqn", env, params={"warmup_steps": 60, "batch_size": 16}, checkpoint=checkpoints)
    for i in range(2):
        rec = auvlab.run_episode(env, learner, 5, i)
        assert rec["steps"] == int(rows[i]["steps"])
        assert f"{rec['return']:.6f}" == rows[i]["return"]
    with pytest.raises(ValueError, match="not a learner"):
        auvlab.Agent("greedy", env, checkpoint=checkpoints)
