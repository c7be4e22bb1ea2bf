"""auvlab from Python: the C++ tracking environment with Gymnasium's Env API (docs/python.md).

    import auvlab
    env = auvlab.Env("scenes/default.yaml", overrides={"episode.max_steps": 400})
    obs, info = env.reset(seed=1)                                 # float32; Env(..., float64=True) for float64
    env.observation_space, env.action_space                       # auvlab.spaces: Box, Tuple(Discrete, Box)
    obs, reward, terminated, truncated, info = env.step((d, c))   # d in [0, 5), c: 4 floats in [-1, 1]
    env.step((d, c), clip=True)                                   # c clamped into [-1, 1] instead of refused
    agent = auvlab.Agent("greedy", env)                           # or a learner with checkpoint=...
    learner = auvlab.Learner("dhea_mecd", env, params={"seed": 1})  # trained from Python
    record, stats = auvlab.train_episode(env, learner, seed=1, index=0)   # as `auvlab train` does
    envs = auvlab.VectorEnv("scenes/tracking_9d.yaml", 64, threads=2)   # stepped in C++, GIL released
"""
from . import spaces  # noqa: F401
from ._auvlab import Agent, ConfigError, Learner, episode_seed  # noqa: F401
from .env import Env  # noqa: F401
from .vector import VectorEnv  # noqa: F401
from . import wrappers  # noqa: F401

__all__ = ["Agent", "ConfigError", "Env", "Learner", "VectorEnv", "episode_seed", "run_episode", "spaces",
           "train_episode", "wrappers"]


def run_episode(env, agent, seed, index):
    """One episode as `auvlab run --seed SEED` runs episode INDEX; returns env.record(). The agent's
    parameters are clamped into [-1, 1] as `auvlab run`'s execution layer clamps them."""
    s = episode_seed(seed, index)
    env.reset(seed=s)
    agent.begin_episode(env, s)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(agent.act(env), clip=True)
        done = terminated or truncated
    return env.record()


def train_episode(env, learner, seed, index):
    """One training episode as `auvlab train --seed SEED` runs episode INDEX: the env reset to the
    episode's seed, learner.begin_episode(seed), then each step act, step (the parameters clamped into
    [-1, 1] as the execution layer clamps them), observe the transition (the action as the learner chose
    it), update; returns (env.record(), learner.episode_stats()), the row of episodes.csv. The learner
    must be in training mode (a new Learner is)."""
    s = episode_seed(seed, index)
    obs, _ = env.reset(seed=s)
    learner.begin_episode(s)
    done = False
    while not done:
        action = learner.act(obs)
        next_obs, reward, terminated, truncated, _ = env.step(action, clip=True)
        learner.observe(obs, action, reward, next_obs, terminated, truncated)
        learner.update()
        obs = next_obs
        done = terminated or truncated
    return env.record(), learner.episode_stats()
