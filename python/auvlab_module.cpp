// auvlab._auvlab: the C++ tracking environment from Python, with the Gymnasium API's semantics (reset
// returns (obs, info); step returns (obs, reward, terminated, truncated, info)) without depending on the
// gymnasium package, plus the built-in and plugin agents and a checkpointed learner's greedy action.
// Observations are numpy float64 arrays; the action is (d, c): a maneuver index and 4 parameters.
//
// Thread safety: an Env and its Agents belong to one Python thread; the GIL is held throughout.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "auvlab/agents/agent.h"
#include "auvlab/env/tracking_env.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/scene/scene_loader.h"

namespace py = pybind11;

namespace {
using auvlab::HybridAction;
using auvlab::TrackingEnv;

/// One registry per process: plugins are shared libraries, loaded once.
const auvlab::PluginRegistry& registry() {
  static const auvlab::PluginRegistry instance;
  return instance;
}

std::vector<std::string> overrideArgs(const py::dict& overrides) {
  std::vector<std::string> out;
  for (const auto& [k, v] : overrides)
    out.push_back(py::str(k).cast<std::string>() + "=" + py::str(v).cast<std::string>());
  return out;
}

py::array_t<double> toArray(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

std::string pythonRepr(const py::handle& value) {
  return py::repr(value).cast<std::string>();
}

/// The maneuver index d: an integer (a Python or numpy integer, not a bool) in [0, kManeuvers).
int toManeuver(const py::handle& d) {
  const std::string range = "[0, " + std::to_string(auvlab::kManeuvers) + ")";
  if (py::isinstance<py::bool_>(d) || !PyIndex_Check(d.ptr()))
    throw py::type_error("maneuver d must be an integer in " + range + ", not " + pythonRepr(d));
  const auto index = py::reinterpret_steal<py::int_>(PyNumber_Index(d.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long value = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || value < 0 || value >= auvlab::kManeuvers)
    throw py::value_error("maneuver d = " + pythonRepr(index) + " is not in " + range);
  return static_cast<int>(value);
}

/// The parameters c: kActionParams finite numbers in [-1, 1]; with clip, those outside clamped into it.
/// NaN has no nearest value in the range: it is refused either way.
std::array<double, auvlab::kActionParams> toParams(const py::handle& c, bool clip) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(c);
  const char* what = "4 parameters in [-1, 1]";
  static_assert(auvlab::kActionParams == 4, "the messages name 4 parameters");
  if (!array || array.ndim() != 1 || array.size() != auvlab::kActionParams)
    throw py::value_error(std::string("c must hold ") + what + " (a sequence or 1-D array), not " +
                          pythonRepr(c));
  std::array<double, auvlab::kActionParams> out{};
  for (int k = 0; k < auvlab::kActionParams; ++k) {
    const double v = array.at(k);
    const auto name = [&] { return "c[" + std::to_string(k) + "] = " + pythonRepr(py::float_(v)); };
    if (std::isnan(v)) throw py::value_error(name() + " is not a number; c must hold " + what);
    if (!clip && (v < -1.0 || v > 1.0))
      throw py::value_error(name() + " is outside [-1, 1] (step(action, clip=True) clamps it)");
    out[static_cast<std::size_t>(k)] = std::clamp(v, -1.0, 1.0);
  }
  return out;
}

HybridAction toAction(const py::tuple& action, bool clip) {
  if (action.size() != 2) throw py::value_error("action must be (d, c): a maneuver index and 4 parameters");
  HybridAction a;
  a.d = toManeuver(action[0]);
  a.c = toParams(action[1], clip);
  return a;
}

py::tuple fromAction(const HybridAction& a) {
  return py::make_tuple(a.d, py::array_t<double>(auvlab::kActionParams, a.c.data()));
}

py::dict recordDict(const auvlab::EpisodeRecord& r) {
  py::dict d;
  d["return"] = r.ret;
  d["steps"] = r.steps;
  d["success"] = r.success;
  d["collision"] = r.collision;
  d["out_of_bounds"] = r.out_of_bounds;
  d["targets_captured"] = r.targets_captured;
  d["path_length_m"] = r.path_length_m;
  d["min_clearance_m"] = r.min_clearance_m;
  d["termination"] = auvlab::terminationName(r.termination);
  return d;
}

/// The C++ object of OBJ, a Python object of class T, or a TypeError: T.__new__(T) alone makes an object
/// whose __init__ never ran, which has no C++ object behind it (pybind11 would pass uninitialised memory).
template <class T>
T& initialised(const py::handle& obj, const char* what) {
  const std::string cls = std::string("auvlab.") + T::kPythonName;
  if (!py::isinstance<T>(obj))
    throw py::type_error(std::string(what) + " must be an " + cls + ", not " + pythonRepr(obj));
  if (!reinterpret_cast<py::detail::instance*>(obj.ptr())->get_value_and_holder().holder_constructed())
    throw py::type_error(std::string(what) + " is an " + cls + " whose __init__ never ran (made by " + cls +
                         ".__new__ alone): create it as " + cls + "(...)");
  return obj.cast<T&>();
}

/// A method of T callable from Python only on an initialised T.
template <class T, class R, class... A>
auto method(R (T::*f)(A...)) {
  return [f](const py::object& self, A... a) -> R { return (initialised<T>(self, "self").*f)(a...); };
}
template <class T, class R, class... A>
auto method(R (T::*f)(A...) const) {
  return [f](const py::object& self, A... a) -> R { return (initialised<T>(self, "self").*f)(a...); };
}

/// The environment of one scene file (with --set style overrides).
class Env {
 public:
  static constexpr const char* kPythonName = "Env";

  Env(const std::string& scene_file, const py::dict& overrides)
      : scene_(auvlab::loadScene(scene_file, overrideArgs(overrides))),
        assets_(auvlab::SceneAssets::build(scene_, registry().collisionFactory(scene_.collision.backend))),
        env_(std::make_unique<TrackingEnv>(assets_)) {}

  py::tuple reset(std::uint64_t seed) {
    const auto& obs = env_->reset(seed);
    py::dict info;
    info["seed"] = seed;
    return py::make_tuple(toArray(obs), info);
  }

  py::tuple step(const py::tuple& action, bool clip) {
    if (env_->done()) throw py::value_error("the episode has ended: call reset() first");
    const auvlab::StepResult r = env_->step(toAction(action, clip));
    const bool truncated = r.termination == auvlab::Termination::StepLimit;
    const bool terminated = r.done && !truncated;
    py::dict terms;
    terms["distance"] = r.reward.distance;
    terms["goal"] = r.reward.goal;
    terms["collision"] = r.reward.collision;
    terms["boundary"] = r.reward.boundary;
    py::dict info;
    info["reward_terms"] = terms;
    info["termination"] = auvlab::terminationName(r.termination);
    info["clearance_m"] = r.clearance_m;
    info["captured_now"] = r.captured_now;
    info["step"] = env_->stepCount();
    info["time_s"] = env_->time();
    return py::make_tuple(toArray(*r.observation), r.reward.total(), terminated, truncated, info);
  }

  py::dict observationSpace() const {
    py::dict d;
    d["shape"] = py::make_tuple(env_->layout().dim());
    d["low"] = -1.0;
    d["high"] = 1.0;
    d["names"] = env_->layout().names();
    return d;
  }

  static py::dict actionSpace() {
    std::vector<std::string> maneuvers;
    maneuvers.reserve(auvlab::kManeuvers);
    for (int i = 0; i < auvlab::kManeuvers; ++i) maneuvers.emplace_back(auvlab::maneuverName(i));
    py::dict d;
    d["n"] = auvlab::kManeuvers;
    d["maneuvers"] = maneuvers;
    d["c_shape"] = py::make_tuple(auvlab::kActionParams);
    d["c_low"] = -1.0;
    d["c_high"] = 1.0;
    return d;
  }

  py::dict record() const { return recordDict(env_->record()); }
  bool done() const { return env_->done(); }
  TrackingEnv& env() { return *env_; }
  std::shared_ptr<const auvlab::SceneAssets> assets() const { return assets_; }

 private:
  auvlab::SceneConfig scene_;
  std::shared_ptr<const auvlab::SceneAssets> assets_;
  std::unique_ptr<TrackingEnv> env_;
};

/// A built-in, planner or plugin agent by alias; with `checkpoint`, a learner acting greedily.
class PyAgent {
 public:
  static constexpr const char* kPythonName = "Agent";

  PyAgent(const std::string& name, const py::object& env, const py::dict& params,
          const std::string& checkpoint) {
    auvlab::AgentConfig config;
    config.name = name;
    for (const auto& [k, v] : params)
      config.params.push_back({py::str(k).cast<std::string>(), py::str(v).cast<std::string>(), {}});
    agent_ = auvlab::makeJobAgent(registry(), config, initialised<Env>(env, "env").assets(), checkpoint);
  }
  void beginEpisode(const py::object& env, std::uint64_t seed) {
    agent_->beginEpisode(initialised<Env>(env, "env").env(), seed);
  }
  py::tuple act(const py::object& env) { return fromAction(agent_->act(initialised<Env>(env, "env").env())); }

 private:
  std::unique_ptr<auvlab::Agent> agent_;
};
}  // namespace

PYBIND11_MODULE(_auvlab, m) {
  m.doc() = "auvlab: collision-aware AUV tracking environment (C++), with Gymnasium-style semantics";
  py::register_exception<auvlab::ConfigError>(m, "ConfigError", PyExc_ValueError);
  m.def("episode_seed", &auvlab::episodeSeed, py::arg("seed"), py::arg("index"),
        "the seed `auvlab run --seed SEED` gives episode INDEX");
  py::class_<Env>(m, "Env")
      .def(py::init<const std::string&, const py::dict&>(), py::arg("scene"),
           py::arg("overrides") = py::dict())
      .def("reset", method(&Env::reset), py::arg("seed"), "start an episode; returns (obs, info)")
      .def("step", method(&Env::step), py::arg("action"), py::kw_only(), py::arg("clip") = false,
           "apply (d, c); returns (obs, reward, terminated, truncated, info). A parameter outside [-1, 1] is "
           "a ValueError, or clamped into it with clip=True")
      .def_property_readonly("observation_space", method(&Env::observationSpace))
      .def_property_readonly_static("action_space", [](const py::object&) { return Env::actionSpace(); })
      .def("record", method(&Env::record), "the episode so far, as episodes.csv")
      .def_property_readonly("done", method(&Env::done));
  py::class_<PyAgent>(m, "Agent")
      .def(py::init<const std::string&, const py::object&, const py::dict&, const std::string&>(),
           py::arg("name"), py::arg("env"), py::arg("params") = py::dict(), py::arg("checkpoint") = "")
      .def("begin_episode", method(&PyAgent::beginEpisode), py::arg("env"), py::arg("seed"))
      .def("act", method(&PyAgent::act), py::arg("env"), "the agent's action (d, c) in env's current state");
}
