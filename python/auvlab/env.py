"""auvlab.Env: the C++ tracking environment (auvlab._auvlab.Env) with Gymnasium's Env API.

Gymnasium's rules, kept without depending on the gymnasium package (tests/integration/python/test_gym_conformance.py
checks them as gymnasium.utils.env_checker.check_env does):

- reset(*, seed=None, options=None) returns (obs, info). With a seed, the episode is that seed's (the
  seed `auvlab run` gives an episode, so a Python loop replays a run) and np_random is reseeded from it;
  without one, the episode's seed is drawn from np_random, which the first use seeds from entropy.
- step(action, *, clip=False), the C++ method itself (no Python runs in a step), returns (obs, reward,
  terminated, truncated, info); the action is (d, c), a member of action_space; a parameter outside
  [-1, 1] or not finite is a ValueError naming it, or clamped into the range with clip=True (NaN is
  refused either way).
- observations are float32 (float64=True in the constructor gives float64), members of
  observation_space, a Box(0, 1, (dim,)): every feature is normalised to [0, 1].
- render() with render_mode "rgb_array" is an H x W x 3 uint8 top-down picture of the episode so far;
  with "human" it writes the 3-D replay page of the episode so far (`auvlab view`'s page, built from the
  scene, the episode's seed and the frames recorded after reset and each step) to render_path, and
  returns None. Steps never write: the page is written when render() is called.
- close() is idempotent; an Env is a context manager; unwrapped is the env itself; spec is None (the
  auvlab.gym.GymEnv that gymnasium.make gives carries its EnvSpec).
- pickle gives an env of the same scene file, overrides, options and np_random state, before its first
  reset: its next reset(seed=s)/step sequence (and a reset() without a seed) equal the original's.
  copy.copy and copy.deepcopy are refused (an episode's state cannot be copied).
"""
import os
import re
import tempfile
import warnings

import numpy as np

from . import _auvlab, spaces
from ._render import TopDown

__all__ = ["Env"]

_core = _auvlab.Env
_SEED_LIMIT = 2**64


def _restore(scene, overrides, options, rng_state, rng_seed, spec):
    env = Env(scene, overrides, **options)
    if rng_state is not None:
        generator = getattr(np.random, rng_state["bit_generator"])()
        generator.state = rng_state
        env._np_random = np.random.Generator(generator)
        env._np_random_seed = rng_seed
    env._spec = spec
    return env


def _python_wording(message, overrides):
    """A ConfigError's message about an override in Python's words: `--set KEY=VALUE:1:1: ...` (the
    command line's) becomes `overrides['KEY'] = VALUE: ...`."""
    for key, value in overrides.items():
        prefix = re.match(r"--set " + re.escape(f"{key}={value}") + r"(?::\d+:\d+)?: ", message)
        if prefix:
            return f"overrides[{key!r}] = {value!r}: " + message[prefix.end():]
    return message


def _page_path(render_path, render_mode):
    """The checked path of the replay page: an absolute file path whose folder exists; None (a fresh
    temporary folder at the first render) when none is given."""
    if render_path is None:
        return None
    if render_mode != "human":
        raise ValueError(f"render_path = {render_path!r} is where render_mode='human' writes its page; "
                         f"render_mode is {render_mode!r}")
    path = os.path.abspath(os.fspath(render_path))
    if os.path.isdir(path):
        raise ValueError(f"render_path = {render_path!r} is a directory; name the page's file in it")
    if not os.path.isdir(os.path.dirname(path)):
        raise ValueError(f"render_path = {render_path!r}: no directory {os.path.dirname(path)!r} to write it in")
    return path


def _episode_seed(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an integer in [0, 2**64) or None, not {seed!r}")
    seed = int(seed)
    if not 0 <= seed < _SEED_LIMIT:
        raise ValueError(f"seed = {seed} is not in [0, 2**64)")
    return seed


def _check_no_reset_options(options, owner):
    """reset's options as Gymnasium passes them: None or a dict (else TypeError); the environments take
    none, so a non-empty dict is a ValueError naming its keys."""
    if options is not None and not isinstance(options, dict):
        raise TypeError(f"options must be a dict or None, not {options!r}")
    if options:
        raise ValueError(f"{owner}.reset takes no options, not {sorted(map(str, options))}")


class _ClosedOnExit:
    """The context-manager protocol over close(): `with ... as env:` closes the environment on leaving
    the block, also when it raises (the exception propagates)."""

    def __enter__(self):
        self._require_init()
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class Env(_ClosedOnExit, _core):
    """Env(scene, overrides=None, *, float64=False, render_mode=None, render_path=None): the environment
    of one scene file, with `--set` style overrides ({"episode.max_steps": 400}). float64=True gives
    float64 observations; render_mode is None, "rgb_array" or "human"; render_path is the file
    render_mode "human" writes its page to (its folder must exist; None: episode.html in a temporary
    folder made at the first render(), named by env.render_path)."""

    # render_fps: one frame per decision step of the default 0.5 s; each env's own metadata has its
    # scene's (1 / episode.dt_s), so a video of its frames runs in simulated real time.
    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 2.0}

    def __init__(self, scene, overrides=None, *, float64=False, render_mode=None, render_path=None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r} is not one of {self.metadata['render_modes']} or None")
        page = _page_path(render_path, render_mode)
        scene = os.path.abspath(os.fspath(scene))
        overrides = dict(overrides or {})
        try:
            super().__init__(scene, overrides, float64=bool(float64))
        except _auvlab.ConfigError as e:
            worded = _python_wording(str(e), overrides)
            if worded == str(e):
                raise
            raise _auvlab.ConfigError(worded) from None
        self._scene_file = scene
        self._overrides = overrides
        self._options = {"float64": bool(float64), "render_mode": render_mode, "render_path": page}
        self._render_mode = render_mode
        self._render_path = page
        self._np_random = None
        self._np_random_seed = None
        self._spec = None
        self.metadata = dict(Env.metadata, render_fps=1.0 / float(self._scene_state()["dt_s"]))
        dtype = np.float64 if float64 else np.float32
        self._observation_space = spaces.Box(0.0, 1.0, (len(self.observation_names),), dtype)
        self._action_space = spaces.Tuple((spaces.Discrete(len(self.maneuvers)),
                                           spaces.Box(-1.0, 1.0, (4,), np.float32)))
        self._top_down = TopDown(self) if render_mode == "rgb_array" else None
        self._set_recording(render_mode is not None)  # the C++ reset and step record the episode's frames

    # Gymnasium's attributes -------------------------------------------------------------------------
    @property
    def observation_space(self):
        _core._require_init(self)
        return self._observation_space

    @property
    def action_space(self):
        """Tuple(Discrete(5), Box(-1, 1, (4,), float32)): the maneuver d and its 4 parameters c."""
        _core._require_init(self)
        return self._action_space

    @property
    def render_mode(self):
        _core._require_init(self)
        return self._render_mode

    @property
    def render_path(self):
        """The file render_mode "human" writes its page to (None until the first render() when the
        constructor was given none)."""
        _core._require_init(self)
        return self._render_path

    @property
    def spec(self):
        """None, or the gymnasium EnvSpec the env was made from (auvlab.gym)."""
        _core._require_init(self)
        return self._spec

    @spec.setter
    def spec(self, value):
        _core._require_init(self)
        self._spec = value

    @property
    def unwrapped(self):
        _core._require_init(self)
        return self

    @property
    def np_random(self):
        """The generator a reset() without a seed draws the episode's seed from; seeded from entropy on
        first use, reseeded by reset(seed=...)."""
        _core._require_init(self)
        if self._np_random is None:
            self._np_random, self._np_random_seed = spaces.np_random()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        _core._require_init(self)
        if not isinstance(value, np.random.Generator):
            raise TypeError(f"np_random must be a numpy.random.Generator, not {value!r}")
        self._np_random, self._np_random_seed = value, -1

    @property
    def np_random_seed(self):
        """The seed np_random was made from (-1 when it was assigned; None before first use)."""
        _core._require_init(self)
        if self._np_random is None:
            self.np_random  # noqa: B018 - seeds it, as Gymnasium does
        return self._np_random_seed

    # reset / step / render / close ------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        """Starts an episode; returns (obs, info), info["seed"] the episode's seed."""
        _core._require_init(self)
        _check_no_reset_options(options, "auvlab.Env")
        if seed is not None:
            episode = _episode_seed(seed)
            self._np_random, self._np_random_seed = spaces.np_random(episode)
        else:
            episode = int(self.np_random.integers(0, _SEED_LIMIT, dtype=np.uint64))
        return _core.reset(self, episode)

    def render(self):
        """render_mode "rgb_array": an H x W x 3 uint8 top-down picture of the episode so far (workspace,
        obstacles, the vehicle's track, the targets). "human": writes the self-contained 3-D replay page
        of the episode so far (one frame after reset and one after each step) to render_path, replacing
        the last one written, and returns None. render_mode None: None, with a warning."""
        _core._require_init(self)
        if self._render_mode == "human":
            if self._render_path is None:
                self._render_path = os.path.join(tempfile.mkdtemp(prefix="auvlab-view-"), "episode.html")
            self._write_view(self._render_path)
            return None
        if self._top_down is None:
            warnings.warn("render() of an auvlab.Env made without render_mode: pass render_mode='rgb_array' "
                          "or 'human'", stacklevel=2)
            return None
        return self._top_down.image()

    def close(self):
        """Releases the render buffers; idempotent. The env holds no files, windows or processes."""
        _core._require_init(self)
        if self._top_down is not None:
            self._top_down.release()

    # pickling ---------------------------------------------------------------------------------------
    def __reduce__(self):
        _core._require_init(self)
        state = None if self._np_random is None else self._np_random.bit_generator.state
        return (_restore, (self._scene_file, dict(self._overrides), dict(self._options), state,
                           self._np_random_seed, self._spec))

    def __copy__(self):
        raise TypeError("an auvlab.Env cannot be copied (an episode's state cannot be); pickle gives an env of "
                        "the same scene, options and seed state, before its first reset")

    def __deepcopy__(self, memo):
        self.__copy__()

    def __repr__(self):
        try:
            _core._require_init(self)
        except TypeError:
            return "<auvlab.Env whose __init__ never ran>"
        return f"<auvlab.Env {os.path.basename(self._scene_file)} overrides={self._overrides}>"


Env.__module__ = "auvlab"
