"""auvlab from Python: the C++ tracking environment with Gymnasium's Env API (docs/python.md).

    import auvlab
    env = auvlab.Env("scenes/default.yaml", overrides={"episode.max_steps": 400})
    obs, info = env.reset(seed=1)                                 # float32; Env(..., float64=True) for float64
    env.observation_space, env.action_space                       # auvlab.spaces: Box, Tuple(Discrete, Box)
    obs, reward, terminated, truncated, info = env.step((d, c))   # d in [0, 5), c: 4 floats in [-1, 1]
    env.step((d, c), clip=True)                                   # c clamped into [-1, 1] instead of refused
    agent = auvlab.Agent("greedy", env)                           # or a learner with checkpoint=...
    envs = auvlab.VectorEnv("scenes/tracking_9d.yaml", 64, threads=2)   # stepped in C++, GIL released
"""
from . import spaces  # noqa: F401
from ._auvlab import Agent, ConfigError, episode_seed  # noqa: F401
from .env import Env  # noqa: F401
from .vector import VectorEnv  # noqa: F401
from . import wrappers  # noqa: F401

__all__ = ["Agent", "ConfigError", "Env", "VectorEnv", "episode_seed", "run_episode", "spaces", "wrappers"]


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
