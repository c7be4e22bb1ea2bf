"""auvlab from Python: the C++ tracking environment with Gymnasium's reset/step semantics.

    import auvlab
    env = auvlab.Env("scenes/default.yaml", overrides={"episode.max_steps": 400})
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step((d, c))   # d in [0, 5), c: 4 floats in [-1, 1]
    env.step((d, c), clip=True)                                   # c clamped into [-1, 1] instead of refused
    agent = auvlab.Agent("greedy", env)                           # or a learner with checkpoint=...
"""
from ._auvlab import Agent, ConfigError, Env, episode_seed  # noqa: F401

__all__ = ["Agent", "ConfigError", "Env", "episode_seed", "run_episode"]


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
