"""auvlab.Learner: the C++ learner plugins trained from a Python loop. On learning_basic with a fixed
seed, the loop (auvlab.train_episode, or the same calls written out) writes the episodes.csv `auvlab
train` writes, byte for byte; a learner saved and loaded from Python continues exactly; bad observations
and actions are errors naming what is wrong. Run by ctest (Python.Pytest) with AUVLAB_BINARY naming the
built `auvlab`."""
import copy
import json
import os
import pickle
import subprocess

import numpy as np
import pytest

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BINARY = os.environ.get("AUVLAB_BINARY", os.path.join(ROOT, "build", "bin", "auvlab"))
SCENE = os.path.join(ROOT, "scenes", "learning_basic.yaml")
SEED = 900321
# episodes.csv's columns before the learner's statistics (run/episode_runner.h).
COLUMNS = ["episode", "return", "steps", "success", "collision", "out_of_bounds", "targets_captured",
           "path_length_m", "min_clearance_m", "interventions", "steps_overridden", "termination"]


def every_learner():
    """Each learner `auvlab plugins` lists, with a short warm-up (or rollout) where it declares one, so that
    a few episodes of 80 steps hold many updates."""
    listing = json.loads(subprocess.run([BINARY, "plugins", "--json"], check=True, capture_output=True,
                                        text=True).stdout)
    out = []
    for p in listing["plugins"]:
        if p["kind"] == "learner":
            declared = {d["name"] for d in p["params"]}
            out.append((p["alias"], {k: 64 for k in ("warmup_steps", "rollout_steps") if k in declared}))
    return out


LEARNERS = every_learner()


def csv_row(index, record, stats):
    """The row `auvlab train` writes (episodeCsvRow and the statistics at %.6g); no supervisor, so no
    interventions."""
    r = record
    row = (f"{index},{r['return']:.6f},{r['steps']},{int(r['success'])},{int(r['collision'])},"
           f"{int(r['out_of_bounds'])},{r['targets_captured']},{r['path_length_m']:.4f},"
           f"{r['min_clearance_m']:.4f},0,0,{r['termination']}")
    return row + "".join(",%.6g" % stats[k] for k in sorted(stats))


def train_in_python(name, params, episodes, float64=False):
    env = auvlab.Env(SCENE, float64=float64)
    learner = auvlab.Learner(name, env, params=params)
    lines = []
    for i in range(episodes):
        record, stats = auvlab.train_episode(env, learner, SEED, i)
        if i == 0:
            lines.append(",".join(COLUMNS + sorted(stats)))
        lines.append(csv_row(i, record, stats))
    return "\n".join(lines) + "\n"


def train_with_the_binary(tmp_path, name, params, episodes):
    out = tmp_path / "train"
    sets = [arg for k, v in params.items() for arg in ("--set", f"agent.params.{k}={v}")]
    subprocess.run([BINARY, "train", SCENE, "--agent", name, "--episodes", str(episodes), "--seed", str(SEED),
                    "--out", str(out), "--quiet", *sets], check=True, capture_output=True, text=True)
    return (out / "episodes.csv").read_text()


def test_the_loop_covers_dhea_mecd_and_every_baseline():
    assert {"dhea_mecd", "dhea_mecd_paper", "dqn", "mpdqn", "pdqn", "ddpg", "sac", "ppo", "trpo", "ac"} <= \
        {name for name, _ in LEARNERS}


@pytest.mark.parametrize("name,params", LEARNERS, ids=[n for n, _ in LEARNERS])
def test_a_python_training_loop_writes_the_episodes_csv_auvlab_train_writes(tmp_path, name, params):
    expected = train_with_the_binary(tmp_path, name, params, 4)
    assert train_in_python(name, params, 4) == expected
    header = expected.splitlines()[0].split(",")
    last = dict(zip(header, expected.splitlines()[-1].split(",")))
    assert float(last["updates_total"]) > 0  # the episodes trained, not only acted


def test_float64_observations_train_the_same_as_float32():
    # The learners compute in float32; the env's float32 observation is that rounding of the float64 one.
    name = "dhea_mecd"
    params = dict(LEARNERS)[name]
    assert train_in_python(name, params, 2, float64=True) == train_in_python(name, params, 2)


def test_the_loop_written_out_is_train_episode():
    env = auvlab.Env(SCENE)
    learner = auvlab.Learner("mpdqn", env, params={"warmup_steps": 32})
    updates = 0
    for i in range(2):
        s = auvlab.episode_seed(SEED, i)
        obs, _ = env.reset(seed=s)
        learner.begin_episode(s)
        terminated = truncated = False
        while not (terminated or truncated):
            action = learner.act(obs)
            next_obs, reward, terminated, truncated, _ = env.step(action, clip=True)
            learner.observe(obs, action, reward, next_obs, terminated, truncated)
            updates += learner.update()
            obs = next_obs
        stats = learner.episode_stats()
    assert updates > 0 and stats["updates_total"] == updates
    twin_env = auvlab.Env(SCENE)
    twin = auvlab.Learner("mpdqn", twin_env, params={"warmup_steps": 32})
    for i in range(2):
        twin_record, twin_stats = auvlab.train_episode(twin_env, twin, SEED, i)
    assert twin_stats == stats and twin_record == env.record()


def test_a_learner_saved_and_loaded_from_python_continues_exactly(tmp_path):
    name, params = "mpdqn", {"warmup_steps": 32}
    env = auvlab.Env(SCENE)
    straight = auvlab.Learner(name, env, params=params)
    rows = [csv_row(i, *auvlab.train_episode(env, straight, SEED, i)) for i in range(4)]

    first = auvlab.Learner(name, env, params=params)
    for i in range(2):
        auvlab.train_episode(env, first, SEED, i)
    first.save(str(tmp_path / "learner"))
    resumed = auvlab.Learner(name, env, params=params)
    resumed.load(str(tmp_path / "learner"))
    assert [csv_row(i, *auvlab.train_episode(env, resumed, SEED, i)) for i in (2, 3)] == rows[2:]

    # Evaluation: greedy, the same action for the same observation.
    resumed.set_training(False)
    obs, _ = env.reset(seed=5)
    (d1, c1), (d2, c2) = resumed.act(obs), resumed.act(obs)
    assert d1 == d2 and np.array_equal(c1, c2) and np.all(np.abs(c1) <= 1.0)


def test_bad_observations_and_actions_are_value_errors_naming_them():
    env = auvlab.Env(SCENE)
    learner = auvlab.Learner("mpdqn", env)
    assert learner.name == "mpdqn" and learner.observation_dim == env.observation_space.shape[0] == 18
    obs, _ = env.reset(seed=1)
    with pytest.raises(ValueError, match="obs must be the env's observation: 18 numbers"):
        learner.act(obs[:9])
    action = learner.act(obs)
    with pytest.raises(ValueError, match="next_obs must be the env's observation"):
        learner.observe(obs, action, 0.0, np.zeros(17), False, False)
    with pytest.raises(ValueError, match=r"maneuver d = 7 is not in \[0, 5\)"):
        learner.observe(obs, (7, action[1]), 0.0, obs, False, False)
    with pytest.raises(ValueError, match="c must hold 4 parameters"):
        learner.observe(obs, (0, [0.0, 0.0]), 0.0, obs, False, False)
    with pytest.raises(auvlab.ConfigError, match="agent 'greedy' is not a learner"):
        auvlab.Learner("greedy", env)
    for bad in (None, "scenes/learning_basic.yaml", auvlab.Agent("greedy", env)):
        with pytest.raises(TypeError, match="env must be an auvlab.Env"):
            auvlab.Learner("mpdqn", bad)
    for duplicate in (copy.copy, copy.deepcopy, pickle.dumps):  # a learner's state is its checkpoint
        with pytest.raises(TypeError):
            duplicate(learner)
