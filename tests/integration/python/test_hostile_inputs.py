"""The Python module (python/auvlab) under inputs a careless or hostile caller gives (issue 39): an object
whose __init__ never ran, an object of another class where the module expects its own, and actions
outside the action space. Each is a Python exception naming what is wrong, never a crash or a silent
change of the action. Run by ctest (Python.Pytest)."""
import copy
import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import auvlab

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
SCENE = os.path.join(ROOT, "scenes", "learning_basic.yaml")

# Every class the module exports, and a call of each of its methods and properties on an object.
CALLS = {
    auvlab.Env: {
        "reset": lambda o, env: o.reset(seed=1),
        "step": lambda o, env: o.step((0, [0, 0, 0, 0])),
        "record": lambda o, env: o.record(),
        "observation_space": lambda o, env: o.observation_space,
        "action_space": lambda o, env: o.action_space,
        "observation_names": lambda o, env: o.observation_names,
        "done": lambda o, env: o.done,
        "render": lambda o, env: o.render(),
        "render_mode": lambda o, env: o.render_mode,
        "render_path": lambda o, env: o.render_path,
        "close": lambda o, env: o.close(),
        "np_random": lambda o, env: o.np_random,
        "np_random_seed": lambda o, env: o.np_random_seed,
        "spec": lambda o, env: o.spec,
        "unwrapped": lambda o, env: o.unwrapped,
        "__enter__": lambda o, env: o.__enter__(),
        "__reduce__": lambda o, env: pickle.dumps(o),
    },
    auvlab.VectorEnv: {
        "reset": lambda o, env: o.reset(seed=1),
        "step": lambda o, env: o.step(([0], [[0, 0, 0, 0]])),
        "num_envs": lambda o, env: o.num_envs,
        "threads": lambda o, env: o.threads,
        "observation_names": lambda o, env: o.observation_names,
        "close": lambda o, env: o.close(),
        "__enter__": lambda o, env: o.__enter__(),
    },
    auvlab.Agent: {
        "begin_episode": lambda o, env: o.begin_episode(env, 1),
        "act": lambda o, env: o.act(env),
    },
    auvlab.Learner: {
        "name": lambda o, env: o.name,
        "observation_dim": lambda o, env: o.observation_dim,
        "set_training": lambda o, env: o.set_training(False),
        "begin_episode": lambda o, env: o.begin_episode(1),
        "act": lambda o, env: o.act(env.reset(seed=1)[0]),
        "observe": lambda o, env: o.observe(env.reset(seed=1)[0], (0, [0, 0, 0, 0]), 0.0, env.reset(seed=1)[0],
                                            False, False),
        "update": lambda o, env: o.update(),
        "episode_stats": lambda o, env: o.episode_stats(),
        "save": lambda o, env: o.save("learner"),
        "load": lambda o, env: o.load("learner"),
    },
}


# Class-level constants, the same for every object and readable without one: not methods of an object.
CONSTANTS = {auvlab.Env: {"metadata", "maneuvers"}, auvlab.VectorEnv: {"metadata", "render_mode", "spec"},
             auvlab.Agent: set(), auvlab.Learner: set()}


def exported_classes():
    return [v for v in vars(auvlab).values() if isinstance(v, type) and not issubclass(v, BaseException)]


def test_every_exported_class_and_each_of_its_methods_is_covered_here():
    assert set(exported_classes()) == set(CALLS)
    for cls, calls in CALLS.items():
        public = {n for n in dir(cls) if not n.startswith("_")} - CONSTANTS[cls]
        assert public == {n for n in calls if not n.startswith("_")}, cls


def in_a_child(code):
    """Runs CODE in a Python process of its own: a crash there is an exit by a signal, not this test's."""
    path = os.pathsep.join([os.path.dirname(os.path.abspath(__file__)), os.environ.get("PYTHONPATH", "")])
    env = dict(os.environ, SCENE=SCENE, PYTHONPATH=path)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, env=env,
                          timeout=120)


@pytest.mark.parametrize("cls,method", [(c, m) for c, calls in CALLS.items() for m in calls],
                         ids=lambda v: getattr(v, "__name__", v))
def test_an_object_whose_init_never_ran_raises_a_type_error_on_every_method(cls, method):
    done = in_a_child(f"""
        import os, pickle, auvlab
        from test_hostile_inputs import CALLS
        env = auvlab.Env(os.environ["SCENE"])
        env.reset(seed=1)
        bare = auvlab.{cls.__name__}.__new__(auvlab.{cls.__name__})
        try:
            CALLS[auvlab.{cls.__name__}]["{method}"](bare, env)
        except TypeError as e:
            print("TypeError:", e)
        """)
    assert done.returncode == 0, f"exit {done.returncode}: {done.stderr}"
    assert "__init__ never ran" in done.stdout and f"auvlab.{cls.__name__}(" in done.stdout, done.stdout


@pytest.mark.parametrize("call", ["construct"] + list(CALLS[auvlab.Agent]))
def test_an_env_argument_whose_init_never_ran_or_of_another_class_raises_a_type_error(call):
    done = in_a_child(f"""
        import os, auvlab
        from test_hostile_inputs import CALLS
        env = auvlab.Env(os.environ["SCENE"])
        agent = auvlab.Agent("greedy", env)
        for bad in (auvlab.Env.__new__(auvlab.Env), None, "scenes/default.yaml", agent):
            try:
                if "{call}" == "construct":
                    auvlab.Agent("greedy", bad)
                else:
                    CALLS[auvlab.Agent]["{call}"](agent, bad)
            except TypeError as e:
                print("TypeError:", e)
        """)
    assert done.returncode == 0, f"exit {done.returncode}: {done.stderr}"
    lines = done.stdout.splitlines()
    assert len(lines) == 4 and lines[0].startswith("TypeError: env is an auvlab.Env whose __init__ never ran")
    assert all(line.startswith("TypeError: env must be an auvlab.Env, not ") for line in lines[1:]), lines


@pytest.fixture(scope="module")
def env():
    e = auvlab.Env(SCENE)
    e.reset(seed=1)
    return e


def test_a_method_called_on_an_object_of_another_class_raises_a_type_error(env):
    for bad in (42, "env", auvlab.Agent("greedy", env)):
        with pytest.raises(TypeError, match="self must be an auvlab.Env"):
            auvlab.Env.reset(bad, seed=1)
    with pytest.raises(TypeError):
        auvlab.Env.reset(None, seed=1)  # pybind11's own refusal of None as self
    with pytest.raises(TypeError, match="self must be an auvlab.Agent"):
        auvlab.Agent.act(env, env)


def test_an_object_made_by_new_then_init_works_and_copies_are_refused_but_pickling_is_not(env):
    late = auvlab.Env.__new__(auvlab.Env)
    late.__init__(SCENE)
    obs, _ = late.reset(seed=1)
    np.testing.assert_array_equal(obs, auvlab.Env(SCENE).reset(seed=1)[0])
    for duplicate in (copy.copy, copy.deepcopy):  # an episode's state cannot be copied
        with pytest.raises(TypeError, match="cannot be copied"):
            duplicate(env)
    agent = auvlab.Agent("greedy", env)
    for duplicate in (copy.copy, copy.deepcopy, pickle.dumps):
        with pytest.raises(TypeError):
            duplicate(agent)
    # An Env pickles as its scene, overrides, options and seed state (tests/integration/python/test_pickle.py).
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(env)).reset(seed=1)[0], obs)


def fresh(env):
    env.reset(seed=1)
    return env


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf"), 1.0000001, -1.5, 1e300])
@pytest.mark.parametrize("k", range(4))
def test_a_parameter_outside_minus_one_to_one_or_not_finite_is_a_value_error_naming_it(env, k, value):
    c = [0.0] * 4
    c[k] = value
    with pytest.raises(ValueError, match=rf"c\[{k}\] = {repr(value).replace('+', '[+]')} is (outside|not a number)"):
        fresh(env).step((1, c))
    assert env.record()["steps"] == 0  # refused before the step


def test_clip_clamps_a_parameter_outside_the_range_and_still_refuses_nan(env):
    clamped = fresh(env).step((1, [5.0, -np.inf, 0.25, -1.0]), clip=True)
    same = fresh(env).step((1, [1.0, -1.0, 0.25, -1.0]))
    np.testing.assert_array_equal(clamped[0], same[0])
    assert clamped[1] == same[1]
    with pytest.raises(ValueError, match=r"c\[2\] = nan is not a number"):
        fresh(env).step((1, [0, 0, np.nan, 0]), clip=True)
    with pytest.raises(TypeError):
        fresh(env).step((1, [0, 0, 0, 0]), True)  # clip is a keyword only


@pytest.mark.parametrize("c", [[0, 0], [0] * 5, np.zeros((2, 2)), "abcd", [[0]] * 4, 3.0, None])
def test_parameters_that_are_not_four_numbers_are_a_value_error(env, c):
    with pytest.raises(ValueError, match="c must hold 4 parameters"):
        fresh(env).step((1, c))


@pytest.mark.parametrize("d", [-1, 5, 7, 2**63, -2**70, np.int64(9)])
def test_a_maneuver_index_out_of_range_is_a_value_error_naming_it(env, d):
    with pytest.raises(ValueError, match=rf"maneuver d = {int(d)} is not in \[0, 5\)"):
        fresh(env).step((d, [0, 0, 0, 0]))


@pytest.mark.parametrize("d", [1.0, np.float64(2.0), True, "1", None, [1]])
def test_a_maneuver_index_that_is_not_an_integer_is_a_type_error(env, d):
    with pytest.raises(TypeError, match="maneuver d must be an integer in"):
        fresh(env).step((d, [0, 0, 0, 0]))


def test_numpy_integers_and_arrays_of_other_number_types_are_accepted(env):
    a = fresh(env).step((np.int32(1), np.array([1, 0, -1, 0], dtype=np.int8)))
    b = fresh(env).step((1, [1.0, 0.0, -1.0, 0.0]))
    np.testing.assert_array_equal(a[0], b[0])


@pytest.mark.parametrize("action", [5, None, "ab", np.array([1, 0]), {0: 1, 1: [0, 0, 0, 0]}])
def test_an_action_that_is_not_a_tuple_or_list_is_a_type_error(env, action):
    with pytest.raises(TypeError, match=r"action must be \(d, c\), a tuple or list"):
        fresh(env).step(action)
    assert env.record()["steps"] == 0


def test_an_action_as_a_list_is_the_same_action_as_the_tuple_and_other_lengths_are_a_value_error(env):
    a = fresh(env).step([1, [0.5, 0.0, 0.0, 0.0]])
    b = fresh(env).step((1, [0.5, 0.0, 0.0, 0.0]))
    np.testing.assert_array_equal(a[0], b[0])
    for bad in ((1,), (1, [0, 0, 0, 0], 2), []):
        with pytest.raises(ValueError, match=r"action must be \(d, c\)"):
            fresh(env).step(bad)
