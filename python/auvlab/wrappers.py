"""Action wrappers for learners that take one kind of action space (issue 43 item 7): the hybrid action
(d, c) of auvlab.Env and auvlab.VectorEnv as one Discrete choice (DQN-style learners) or as one flat Box
(what Stable-Baselines3's continuous-action learners need: SB3 has no Tuple action spaces).

    env = auvlab.wrappers.DiscreteActions(auvlab.Env("scenes/tracking_9d.yaml"))     # Discrete(13)
    envs = auvlab.wrappers.DiscreteActions(auvlab.VectorEnv("scenes/tracking_9d.yaml", 8, threads=2))
    env = auvlab.wrappers.FlatActions(auvlab.Env("scenes/tracking_9d.yaml"))         # Box(-1, 1, (9,))

- DiscreteActions: a table of (maneuver, parameters) pairs, by default DQN_TABLE, the `dqn` plugin's 13
  (learners/baselines/hybrid_codec.h): accelerate {+1, +0.5}, yaw and pitch {-1, -0.4, +0.4, +1}, brake
  {0, 1}, hold. Action i is table[i]; a vector env takes an array of N indices (MultiDiscrete).
- FlatActions: Box(-1, 1, (5 + 4,), float32), the `pdqn` family's flat codec: the maneuver is the argmax
  of the first 5 entries (the first on ties), its parameters the last 4 (already in [-1, 1]). A vector
  env takes an (N, 9) array.

Both keep the wrapped env's observations, rewards, ends and infos as they are; the attributes they do
not define (observation_space, np_random, record(), ...) are the wrapped env's. Bad actions are a
ValueError naming what is wrong.
"""
import numpy as np

from . import spaces

__all__ = ["DQN_TABLE", "FLAT_WIDTH", "ActionWrapper", "DiscreteActions", "FlatActions", "flat_to_hybrid"]

MANEUVERS = 5
PARAMETERS = 4
FLAT_WIDTH = MANEUVERS + PARAMETERS


def flat_to_hybrid(action, shape=(FLAT_WIDTH,)):
    """(d, c) of a flat action of `shape` (9 entries, or N x 9): d the argmax of the first 5 (the first
    of equal ones), c the last 4. A ValueError for another shape or a non-finite entry."""
    a = np.asarray(action, dtype=np.float64)
    if a.shape != tuple(shape):
        raise ValueError(f"FlatActions: the action's shape is {a.shape}, not {tuple(shape)}")
    if not np.all(np.isfinite(a)):
        raise ValueError("FlatActions: the action holds NaN or infinity")
    d = np.argmax(a[..., :MANEUVERS], axis=-1)
    c = a[..., MANEUVERS:]
    return (d, c) if a.ndim == 2 else (int(d), c)


def _table():
    out = []
    for m, k, values in ((0, 0, (1.0, 0.5)), (1, 1, (-1.0, -0.4, 0.4, 1.0)), (2, 2, (-1.0, -0.4, 0.4, 1.0)),
                         (3, 3, (0.0, 1.0)), (4, None, (0.0,))):
        for v in values:
            c = np.zeros(PARAMETERS, np.float32)
            if k is not None:
                c[k] = v
            out.append((m, c))
    return tuple(out)


DQN_TABLE = _table()


class ActionWrapper:
    """An env (auvlab.Env or auvlab.VectorEnv) whose actions are translated by `action()` before they
    reach it; everything else is the env's. Gymnasium's ActionWrapper, without gymnasium."""

    def __init__(self, env):
        self.env = env
        self.is_vector = hasattr(env, "num_envs")

    def action(self, action):  # pragma: no cover - abstract
        raise NotImplementedError

    def reset(self, *, seed=None, options=None):
        return self.env.reset(seed=seed, options=options)

    def step(self, action, **kwargs):
        """The wrapped env's step of action(action); keyword arguments (clip=True) go to it."""
        return self.env.step(self.action(action), **kwargs)

    def close(self):
        return self.env.close()

    @property
    def unwrapped(self):
        return getattr(self.env, "unwrapped", self.env)

    def __getattr__(self, name):
        if name.startswith("_") or name == "env":
            raise AttributeError(name)
        return getattr(self.env, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return f"<{type(self).__name__}{self.env!r}>"


class DiscreteActions(ActionWrapper):
    """Action i is table[i] = (maneuver, 4 parameters); Discrete(len(table)), or MultiDiscrete for N envs."""

    def __init__(self, env, table=DQN_TABLE):
        super().__init__(env)
        self.table = tuple((int(d), np.asarray(c, np.float32).reshape(PARAMETERS)) for d, c in table)
        if not self.table:
            raise ValueError("DiscreteActions: the table is empty")
        for i, (d, c) in enumerate(self.table):
            if not 0 <= d < MANEUVERS or not np.all(np.abs(c) <= 1.0):
                raise ValueError(f"DiscreteActions: table[{i}] = ({d}, {c.tolist()}) is not a hybrid action "
                                 f"(maneuver in [0, {MANEUVERS}), parameters in [-1, 1])")
        self._d = np.array([d for d, _ in self.table], np.int64)
        self._c = np.stack([c for _, c in self.table])
        k = len(self.table)
        if self.is_vector:
            self.single_action_space = spaces.Discrete(k)
            self.action_space = spaces.MultiDiscrete([k] * env.num_envs)
        else:
            self.action_space = spaces.Discrete(k)

    def action(self, action):
        index = np.asarray(action)
        shape = (self.env.num_envs,) if self.is_vector else ()
        if index.shape != shape or not np.issubdtype(index.dtype, np.integer):
            wanted = f"an array of {shape[0]} integers" if shape else "an integer"
            raise ValueError(f"DiscreteActions: the action must be {wanted}, not {action!r}")
        if np.any((index < 0) | (index >= len(self.table))):
            raise ValueError(f"DiscreteActions: action {action!r} is outside [0, {len(self.table)})")
        if self.is_vector:
            return self._d[index], self._c[index]
        return int(self._d[index]), self._c[index]


class FlatActions(ActionWrapper):
    """Box(-1, 1, (9,)): 5 maneuver scores (argmax) then 4 parameters; (N, 9) for N envs."""

    def __init__(self, env):
        super().__init__(env)
        if self.is_vector:
            self.single_action_space = spaces.Box(-1.0, 1.0, (FLAT_WIDTH,), np.float32)
            self.action_space = spaces.Box(-1.0, 1.0, (env.num_envs, FLAT_WIDTH), np.float32)
        else:
            self.action_space = spaces.Box(-1.0, 1.0, (FLAT_WIDTH,), np.float32)

    def action(self, action):
        return flat_to_hybrid(action, self.action_space.shape)
