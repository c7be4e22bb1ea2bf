"""auvlab.gym: the shipped scenes as Gymnasium environments, where the gymnasium package is installed.

    import gymnasium, auvlab.gym               # importing auvlab.gym registers the scenes
    env = gymnasium.make("auvlab/tracking_9d-v0", render_mode="rgb_array", overrides={...})

Each scene file in the scenes folder (scenes/*.yaml of the source tree, or $AUVLAB_SCENE_DIR) is
registered as "auvlab/NAME-v0"; the env made is an auvlab.gym.GymEnv, a gymnasium.Env around an
auvlab.Env whose spaces are real gymnasium.spaces objects (Tuple(Discrete(5), Box(-1, 1, (4,), float32))
and Box(0, 1, (dim,), float32 or float64)). Its episodes are auvlab.Env's, seed for seed.

For Stable-Baselines3, whose learners take no Tuple action: auvlab.gym.FlatActions(env), a
gymnasium.ActionWrapper giving Box(-1, 1, (9,)) (auvlab.wrappers.flat_to_hybrid decodes it).

Without gymnasium the module imports all the same: AVAILABLE is False, MISSING says why, and
register(), make(), to_gymnasium_space(), GymEnv(...) and FlatActions(...) raise ImportError saying so;
auvlab.Env, with auvlab.spaces, needs nothing of gymnasium (auvlab.wrappers.FlatActions is the same
flattening for auvlab.Env and auvlab.VectorEnv without it).
"""
import glob
import os

from . import spaces as _spaces
from . import wrappers as _wrappers
from .env import Env

try:
    import gymnasium
except ImportError as _error:  # gymnasium is optional
    gymnasium = None
    MISSING = f"gymnasium is not installed ({_error}); auvlab.Env and auvlab.spaces work without it"
else:
    MISSING = None

AVAILABLE = gymnasium is not None
NAMESPACE = "auvlab"

__all__ = ["AVAILABLE", "MISSING", "FlatActions", "GymEnv", "env_ids", "make", "register", "scene_dir", "scene_files",
           "to_gymnasium_space"]


def _require():
    if gymnasium is None:
        raise ImportError(MISSING)


def scene_dir():
    """The folder of the shipped scenes: $AUVLAB_SCENE_DIR, else the source tree's scenes/ (recorded
    by the build), else the scenes/ three levels above this file; None when there is none."""
    candidates = [os.environ.get("AUVLAB_SCENE_DIR")]
    try:
        from ._paths import SCENE_DIR
        candidates.append(SCENE_DIR)
    except ImportError:
        pass
    candidates.append(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "scenes"))
    for c in candidates:
        if c and os.path.isdir(c):
            return os.path.abspath(c)
    return None


def scene_files():
    """{name: path} of the shipped scene files (the top level of scene_dir(), not its includes)."""
    d = scene_dir()
    if d is None:
        return {}
    return {os.path.splitext(os.path.basename(p))[0]: p for p in sorted(glob.glob(os.path.join(d, "*.yaml")))}


def env_ids():
    """The ids register() gives the shipped scenes: "auvlab/NAME-v0"."""
    return [f"{NAMESPACE}/{name}-v0" for name in scene_files()]


def to_gymnasium_space(space):
    """The gymnasium.spaces object equal to an auvlab.spaces one."""
    _require()
    g = gymnasium.spaces
    if isinstance(space, _spaces.Box):
        return g.Box(space.low, space.high, space.shape, space.dtype)
    if isinstance(space, _spaces.Discrete):
        return g.Discrete(int(space.n), start=int(space.start))
    if isinstance(space, _spaces.Tuple):
        return g.Tuple(tuple(to_gymnasium_space(s) for s in space.spaces))
    raise TypeError(f"not an auvlab.spaces object: {space!r}")


if gymnasium is not None:

    class GymEnv(gymnasium.Env):
        """A gymnasium.Env around auvlab.Env(scene, overrides, float64=..., render_mode=..., render_path=...)."""

        metadata = Env.metadata

        def __init__(self, scene, overrides=None, *, float64=False, render_mode=None, render_path=None):
            self._env = Env(scene, overrides, float64=float64, render_mode=render_mode, render_path=render_path)
            self.render_mode = render_mode
            self.metadata = self._env.metadata
            self.observation_space = to_gymnasium_space(self._env.observation_space)
            self.action_space = to_gymnasium_space(self._env.action_space)

        @property
        def auvlab_env(self):
            """The auvlab.Env behind this one (its record(), observation_names, ...)."""
            return self._env

        def _sync(self):
            self._np_random = self._env._np_random
            self._np_random_seed = self._env._np_random_seed

        def reset(self, *, seed=None, options=None):
            # np_random is the auvlab.Env's: one generator, whichever object it is read from or assigned to
            if self._np_random is not None and self._np_random is not self._env._np_random:
                self._env.np_random = self._np_random
            result = self._env.reset(seed=seed, options=options)
            self._sync()
            return result

        def step(self, action):
            return self._env.step(tuple(action))

        def render(self):
            return self._env.render()

        def close(self):
            self._env.close()

    class FlatActions(gymnasium.ActionWrapper):
        """The hybrid action as one Box(-1, 1, (9,), float32), for learners without Tuple action spaces
        (Stable-Baselines3): auvlab.wrappers.flat_to_hybrid decodes it (the maneuver the argmax of the
        first 5 entries, its parameters the last 4)."""

        def __init__(self, env):
            super().__init__(env)
            self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (_wrappers.FLAT_WIDTH,), "float32")

        def action(self, action):
            return _wrappers.flat_to_hybrid(action)
else:

    class _NeedsGymnasium:
        """What auvlab.gym's gymnasium classes are without gymnasium: calling one raises ImportError."""

        def __init__(self, *args, **kwargs):
            raise ImportError(f"auvlab.gym.{type(self).__name__}: {MISSING}")

    class GymEnv(_NeedsGymnasium):
        pass

    class FlatActions(_NeedsGymnasium):
        pass


def register():
    """Registers every shipped scene as "auvlab/NAME-v0" (done on import when gymnasium is installed);
    returns the ids."""
    _require()
    ids = []
    for name, path in scene_files().items():
        env_id = f"{NAMESPACE}/{name}-v0"
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="auvlab.gym:GymEnv", kwargs={"scene": path},
                               nondeterministic=False)
        ids.append(env_id)
    return ids


def make(name, **kwargs):
    """gymnasium.make("auvlab/NAME-v0", **kwargs) for NAME a shipped scene (or a full id)."""
    _require()
    env_id = name if "/" in name else f"{NAMESPACE}/{name}-v0"
    return gymnasium.make(env_id, **kwargs)


if gymnasium is not None:
    register()
