"""auvlab.gym (issue 43 item 3): it imports without gymnasium and says so cleanly; where gymnasium is
importable it registers every shipped scene as "auvlab/NAME-v0" and makes gymnasium.Env objects with
gymnasium.spaces spaces whose episodes are auvlab.Env's. gymnasium cannot be installed on these machines,
so the second part runs against a stand-in package (STUB below: gymnasium's register/make/Env/spaces
surface, its spaces being auvlab.spaces' classes) in a child process; where the real gymnasium is
installed, the same checks run against it. Run by ctest (Python.Pytest)."""
import importlib.util
import os
import subprocess
import sys
import textwrap

import pytest

import auvlab
import auvlab.gym

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
HAVE_GYMNASIUM = importlib.util.find_spec("gymnasium") is not None

STUB = '''
"""A stand-in for gymnasium (register, make, registry, Env, spaces) for auvlab's tests only."""
import importlib
import numpy as np
from auvlab.spaces import np_random as _np_random
from . import spaces  # noqa: F401

registry = {}


class EnvSpec:
    def __init__(self, id, entry_point, kwargs, nondeterministic):
        self.id, self.entry_point, self.kwargs, self.nondeterministic = id, entry_point, kwargs, nondeterministic

    def make(self, **kwargs):
        return make(self.id, **kwargs)


def register(id, entry_point, kwargs=None, nondeterministic=False, **_):
    registry[id] = EnvSpec(id, entry_point, dict(kwargs or {}), nondeterministic)


def make(id, **kwargs):
    spec = registry[id]
    module, _, name = spec.entry_point.partition(":")
    env = getattr(importlib.import_module(module), name)(**{**spec.kwargs, **kwargs})
    env.unwrapped.spec = spec
    return env


class Env:
    metadata = {"render_modes": []}
    render_mode = None
    spec = None
    _np_random = None
    _np_random_seed = None

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random, self._np_random_seed = _np_random()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random, self._np_random_seed = value, -1

    @property
    def unwrapped(self):
        return self

    def close(self):
        pass


class ActionWrapper(Env):
    """Gymnasium's ActionWrapper: step(a) is env.step(self.action(a)); the rest is the env's."""

    def __init__(self, env):
        self.env = env
        self.observation_space, self.action_space = env.observation_space, env.action_space

    def reset(self, **kwargs):
        return self.env.reset(**kwargs)

    def step(self, action):
        return self.env.step(self.action(action))

    @property
    def unwrapped(self):
        return self.env.unwrapped
'''

CHECKS = '''
import pickle, numpy as np, gymnasium, auvlab, auvlab.gym
assert auvlab.gym.AVAILABLE and auvlab.gym.MISSING is None
ids = auvlab.gym.env_ids()
assert {"auvlab/tracking_9d-v0", "auvlab/tracking_18d-v0", "auvlab/tracking_27d-v0",
        "auvlab/tracking_36d-v0"} <= set(ids), ids
assert all(i in gymnasium.registry for i in ids)
env = gymnasium.make("auvlab/tracking_9d-v0", overrides={"episode.max_steps": 20}, render_mode="rgb_array")
u = env.unwrapped
assert isinstance(u, gymnasium.Env) and isinstance(u, auvlab.gym.GymEnv) and u.spec.id == "auvlab/tracking_9d-v0"
assert isinstance(u.action_space, gymnasium.spaces.Tuple) and isinstance(u.observation_space, gymnasium.spaces.Box)
assert isinstance(u.action_space[0], gymnasium.spaces.Discrete) and u.action_space[0].n == 5
assert u.observation_space.shape == (9,) and u.observation_space.dtype == np.float32
plain = auvlab.Env(auvlab.gym.scene_files()["tracking_9d"], {"episode.max_steps": 20})
u.action_space.seed(3)
obs, info = env.reset(seed=5)
ref, ref_info = plain.reset(seed=5)
assert np.array_equal(obs, ref) and info == ref_info and obs in u.observation_space
assert u._np_random.bit_generator.state == plain.np_random.bit_generator.state
while True:
    a = u.action_space.sample()
    out, ref = env.step(a), plain.step(a)
    assert np.array_equal(out[0], ref[0]) and out[1:4] == ref[1:4], (out, ref)
    if out[2] or out[3]:
        break
img = env.render()
assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
env.reset()
assert env.unwrapped.spec.make(render_mode="rgb_array").reset(seed=5)[1] == {"seed": 5}
copy = pickle.loads(pickle.dumps(u))
assert np.array_equal(copy.reset(seed=5)[0], plain.reset(seed=5)[0])
flat = auvlab.gym.FlatActions(gymnasium.make("auvlab/tracking_9d-v0", overrides={"episode.max_steps": 20}))
assert isinstance(flat.action_space, gymnasium.spaces.Box) and flat.action_space.shape == (9,)
flat.action_space.seed(4)
flat.reset(seed=6)
plain.reset(seed=6)
for _ in range(5):
    a = flat.action_space.sample()
    out, ref = flat.step(a), plain.step(auvlab.wrappers.flat_to_hybrid(a))
    assert np.array_equal(out[0], ref[0]) and out[1:4] == ref[1:4], (out, ref)
env.close(); env.close()
print("OK")
'''


def test_auvlab_gym_imports_without_gymnasium_and_each_of_its_gymnasium_parts_raises_import_error():
    if HAVE_GYMNASIUM:
        pytest.skip("gymnasium is installed here")
    assert auvlab.gym.AVAILABLE is False
    assert "gymnasium is not installed" in auvlab.gym.MISSING
    env = auvlab.Env(os.path.join(ROOT, "scenes", "tracking_9d.yaml"))
    for call in (auvlab.gym.register, lambda: auvlab.gym.make("tracking_9d"),
                 lambda: auvlab.gym.to_gymnasium_space(auvlab.spaces.Discrete(5)),
                 lambda: auvlab.gym.FlatActions(env), lambda: auvlab.gym.GymEnv("tracking_9d")):
        with pytest.raises(ImportError, match="gymnasium is not installed.*work without it"):
            call()
    assert env.reset(seed=1)[0] in env.observation_space  # the rest of the module is unaffected


def test_the_shipped_scenes_are_found_and_named_as_gymnasium_ids():
    files = auvlab.gym.scene_files()
    for name in ("tracking_9d", "tracking_18d", "tracking_27d", "tracking_36d", "default"):
        assert os.path.samefile(files[name], os.path.join(ROOT, "scenes", name + ".yaml"))
        assert f"auvlab/{name}-v0" in auvlab.gym.env_ids()


def run_checks(extra_path):
    path = os.pathsep.join([p for p in (extra_path, os.environ.get("PYTHONPATH", "")) if p])
    return subprocess.run([sys.executable, "-c", CHECKS], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, PYTHONPATH=path))


def test_with_gymnasium_importable_the_scenes_are_registered_and_made_with_gymnasium_spaces(tmp_path):
    if HAVE_GYMNASIUM:
        done = run_checks(None)  # the real package
    else:
        stub = tmp_path / "gymnasium"
        stub.mkdir()
        (stub / "__init__.py").write_text(textwrap.dedent(STUB))
        (stub / "spaces.py").write_text("from auvlab.spaces import Box, Discrete, Space, Tuple  # noqa: F401\n")
        done = run_checks(str(tmp_path))
    assert done.returncode == 0 and done.stdout.strip() == "OK", done.stderr
