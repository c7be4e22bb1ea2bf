"""auvlab.VectorEnv: NUM_ENVS environments of one scene stepped in C++ on native threads, the GIL released
(issue 43 item 4), with Gymnasium's vector API:

    envs = auvlab.VectorEnv("scenes/tracking_9d.yaml", 8, threads=2)
    obs, infos = envs.reset(seed=1)              # env i seeded 1 + i, as gymnasium.vector does
    obs, rewards, terminations, truncations, infos = envs.step(envs.action_space.sample())

- spaces: single_observation_space / single_action_space are one Env's; observation_space is
  Box(0, 1, (N, dim)), action_space Tuple(MultiDiscrete([5] * N), Box(-1, 1, (N, 4), float32)); an
  action is (d, c): N maneuvers and an (N, 4) array of parameters.
- autoreset is Gymnasium's next-step mode (metadata["autoreset_mode"] == "NextStep"): the step after an
  environment's episode ended resets it, ignores its action and gives reward 0, terminated and truncated
  false; infos["seed"] (masked by infos["_seed"]) names each episode started.
- seeds: reset(seed=s) seeds env i with s + i, a list seeds each; env i's unseeded resets (reset()
  and autoresets) draw from its own generator, seeded as a single Env's is, so env i's episodes are
  exactly those of an auvlab.Env given the same seeds and actions, whatever the number of threads.
- a bad action is a ValueError naming the environment and the parameter (clip=True clamps c).
"""
import os

import numpy as np

from . import _auvlab, spaces
from .env import _SEED_LIMIT, _ClosedOnExit, _check_no_reset_options

__all__ = ["VectorEnv"]

_core = _auvlab.VectorEnv


class VectorEnv(_ClosedOnExit, _core):
    """VectorEnv(scene, num_envs, overrides=None, *, threads=1, float64=False)."""

    metadata = {"autoreset_mode": "NextStep", "render_modes": []}
    render_mode = None
    spec = None

    def __init__(self, scene, num_envs, overrides=None, *, threads=1, float64=False):
        scene = os.path.abspath(os.fspath(scene))
        overrides = dict(overrides or {})
        super().__init__(scene, overrides, int(num_envs), int(threads), bool(float64))
        n, dim = self.num_envs, len(self.observation_names)
        dtype = np.float64 if float64 else np.float32
        self.single_observation_space = spaces.Box(0.0, 1.0, (dim,), dtype)
        self.single_action_space = spaces.Tuple((spaces.Discrete(5), spaces.Box(-1.0, 1.0, (4,), np.float32)))
        self.observation_space = spaces.Box(0.0, 1.0, (n, dim), dtype)
        self.action_space = spaces.Tuple((spaces.MultiDiscrete([5] * n), spaces.Box(-1.0, 1.0, (n, 4), np.float32)))
        self._rngs = [None] * n
        self.closed = False

    def _draw(self, i):
        if self._rngs[i] is None:
            self._rngs[i] = spaces.np_random()[0]
        return int(self._rngs[i].integers(0, _SEED_LIMIT, dtype=np.uint64))

    def _seed(self, i, seed):
        if seed is None:
            return self._draw(i)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < _SEED_LIMIT:
            raise ValueError(f"seed for env {i} = {seed!r} is not an integer in [0, 2**64)")
        self._rngs[i] = spaces.np_random(int(seed))[0]
        return int(seed)

    def reset(self, *, seed=None, options=None):
        """Resets every environment; returns (obs, infos)."""
        _core._require_init(self)
        _check_no_reset_options(options, "auvlab.VectorEnv")
        n = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None] * n if seed is None else [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"{len(seeds)} seeds for {n} environments")
        episode = [self._seed(i, s) for i, s in enumerate(seeds)]
        obs = self._reset(episode)
        return obs, {"seed": np.array(episode, np.uint64), "_seed": np.ones(n, bool)}

    def step(self, actions, *, clip=False):
        """Steps every environment (next-step autoreset); returns (obs, rewards, terminations, truncations,
        infos). The infos and the seeds of the environments that reset are made in C++ (the step's
        Python part is this call: at 8 environments a step is about 80 us, which a few microseconds of
        Python per step would show)."""
        if not isinstance(actions, (tuple, list)) or len(actions) != 2:
            raise TypeError(f"actions must be (d, c), a tuple or list: {self.num_envs} maneuver indices and a "
                            f"({self.num_envs}, 4) array of parameters, not {actions!r}")
        d, c = actions
        return self._step(d, c, clip, self._draw)

    def close(self):
        """Idempotent; the environments hold no files, windows or processes."""
        _core._require_init(self)
        self.closed = True

    def __repr__(self):
        return f"<auvlab.VectorEnv num_envs={self.num_envs} threads={self.threads}>"


VectorEnv.__module__ = "auvlab"
