// auvlab._auvlab: the C++ tracking environment from Python, with the Gymnasium API's semantics (reset
// returns (obs, info); step returns (obs, reward, terminated, truncated, info)) without depending on the
// gymnasium package, plus the built-in and plugin agents, a checkpointed learner's greedy action, and the
// learner plugins trained from Python (Learner: act, observe, update, save, load).
// Observations are numpy float32 arrays (float64 when constructed with float64=True); the action is
// (d, c): a maneuver index and 4 parameters. The Python class auvlab.Env (python/auvlab/env.py) derives
// from this one and adds the rest of Gymnasium's Env API (seeding, spaces, render, pickling).
//
// Thread safety: an Env and its Agents and Learners belong to one Python thread; the GIL is held
// throughout.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "auvlab/agents/agent.h"
#include "auvlab/common/file_io.h"
#include "auvlab/env/observation.h"
#include "auvlab/env/tracking_env.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/episode_view.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/world/display_mesh.h"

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

py::array toArray(const std::vector<double>& v, bool float64) {
  if (float64) return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
  py::array_t<float> out(static_cast<py::ssize_t>(v.size()));
  float* dst = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) dst[i] = static_cast<float>(v[i]);
  return out;
}

py::array_t<double> xyz(const auvlab::Vec3& p) {
  return py::array_t<double>(3, p.data());
}

std::string pythonRepr(const py::handle& value) {
  return py::repr(value).cast<std::string>();
}

/// The maneuver index `value` checked: in [0, kManeuvers), else ValueError (`repr` its Python repr).
template <class Repr>
int checkedManeuver(long long value, const Repr& repr) {
  if (value < 0 || value >= auvlab::kManeuvers)
    throw py::value_error("maneuver d = " + repr() + " is not in [0, " + std::to_string(auvlab::kManeuvers) +
                          ")");
  return static_cast<int>(value);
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
  const auto repr = [&] { return pythonRepr(index); };
  return checkedManeuver(overflow != 0 ? -1 : value, repr);  // an overflow is out of range whatever it is
}

/// kActionParams parameters checked: finite numbers in [-1, 1]; with clip, those outside clamped into
/// it. NaN has no nearest value in the range: it is refused either way. The ValueError names the
/// parameter (c[k]) and its value as Python writes it.
std::array<double, auvlab::kActionParams> checkedParams(const double* values, bool clip) {
  static_assert(auvlab::kActionParams == 4, "the messages name 4 parameters");
  std::array<double, auvlab::kActionParams> out{};
  for (int k = 0; k < auvlab::kActionParams; ++k) {
    const double v = values[k];
    const auto name = [&] { return "c[" + std::to_string(k) + "] = " + pythonRepr(py::float_(v)); };
    if (std::isnan(v))
      throw py::value_error(name() + " is not a number; c must hold 4 parameters in [-1, 1]");
    if (!clip && (v < -1.0 || v > 1.0))
      throw py::value_error(name() + " is outside [-1, 1] (step(action, clip=True) clamps it)");
    out[static_cast<std::size_t>(k)] = std::clamp(v, -1.0, 1.0);
  }
  return out;
}

/// The parameters c: a sequence or 1-D array of kActionParams numbers, checked as checkedParams says.
std::array<double, auvlab::kActionParams> toParams(const py::handle& c, bool clip) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(c);
  if (!array || array.ndim() != 1 || array.size() != auvlab::kActionParams)
    throw py::value_error("c must hold 4 parameters in [-1, 1] (a sequence or 1-D array), not " +
                          pythonRepr(c));
  return checkedParams(array.data(), clip);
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

  Env(const std::string& scene_file, const py::dict& overrides, bool float64)
      : scene_(auvlab::loadScene(scene_file, overrideArgs(overrides))),
        assets_(auvlab::SceneAssets::build(scene_, registry().collisionFactory(scene_.collision.backend))),
        env_(std::make_unique<TrackingEnv>(assets_)),
        float64_(float64) {}

  py::tuple reset(std::uint64_t seed) {
    const auto& obs = env_->reset(seed);
    seed_ = seed;
    ++episodes_;
    frames_.clear();
    if (recording_) frames_.append(*env_, nullptr);
    py::dict info;
    info["seed"] = seed;
    return py::make_tuple(toArray(obs, float64_), info);
  }

  void requireInit() const {}

  /// With recording on (render_mode "rgb_array" or "human"), a frame of the episode after reset and
  /// after every step: the replay page's motion, and the top-down picture's track.
  void setRecording(bool on) { recording_ = on; }
  /// The vehicle's x-y in each frame recorded, an (n, 2) array.
  py::array_t<double> track() const {
    py::array_t<double> out({static_cast<py::ssize_t>(frames_.size()), py::ssize_t{2}});
    auto t = out.mutable_unchecked<2>();
    for (std::size_t k = 0; k < frames_.size(); ++k)
      for (int a = 0; a < 2; ++a)
        t(static_cast<py::ssize_t>(k), a) = frames_.vehicle[k][static_cast<std::size_t>(a)];
    return out;
  }

  /// The replay data ("auvlab-episode-view/1") of the episode so far: this env's scene, its seed and the
  /// frames recorded. ValueError before the first reset.
  std::string viewJson() const {
    if (frames_.size() == 0)
      throw py::value_error("no episode to show: render() needs reset() first (with render_mode set)");
    auvlab::EpisodeViewHeader header;
    header.agent = "python";
    header.git_revision = auvlab::gitRevision();
    header.episode = episodes_ - 1;
    header.seed = seed_;
    header.result = env_->record();
    return auvlab::episodeViewJson(assets_, header, frames_);
  }
  /// Writes the replay page of the episode so far to `path`, atomically (ConfigError naming it when it
  /// cannot be written).
  void writeView(const std::string& path) const {
    const std::string page = auvlab::episodeViewHtml(viewJson());
    auvlab::writeFileAtomic(path, page, auvlab::Durability::AtomicOnly);
  }

  /// What a top-down picture needs of the present state: the workspace, the vehicle, the targets.
  py::dict sceneState() const {
    py::dict d;
    d["workspace_min"] = xyz(scene_.workspace.min);
    d["workspace_max"] = xyz(scene_.workspace.max);
    d["vehicle"] = xyz(env_->vehicle().p_W);
    d["yaw"] = env_->vehicle().yaw;
    py::list targets;
    for (const auto& t : env_->targets()) targets.append(py::make_tuple(xyz(t.p_W), t.captured));
    d["targets"] = targets;
    d["capture_radius_m"] = scene_.auv.capture_radius_m;
    d["time_s"] = env_->time();
    d["dt_s"] = scene_.episode.dt_s;
    d["scene"] = scene_.name;
    return d;
  }

  /// Each obstacle's display surface in the world frame at the present time: (name, moving, triangles
  /// as a (T, 3, 3) array of vertices).
  py::list obstacleTriangles() const {
    py::list out;
    for (const auto& o : assets_->obstacles()) {
      const bool moving = o.motion.type != auvlab::ObstacleMotionType::Static;
      const auvlab::Iso3 X_WO = moving ? auvlab::obstaclePoseAt(o, env_->time(), scene_.workspace) : o.X_WO;
      const auvlab::TriangleMesh mesh = auvlab::displayMesh(o.shape);
      py::array_t<double> tri(
          {static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t{3}, py::ssize_t{3}});
      auto t = tri.mutable_unchecked<3>();
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) {
          const auvlab::Vec3 p = X_WO * mesh.vertices[static_cast<std::size_t>(mesh.triangles[i][k])];
          for (int a = 0; a < 3; ++a) t(static_cast<py::ssize_t>(i), k, a) = p[a];
        }
      out.append(py::make_tuple(o.name, moving, tri));
    }
    return out;
  }

  py::tuple step(const py::object& action, bool clip) {
    if (!py::isinstance<py::tuple>(action) && !py::isinstance<py::list>(action))
      throw py::type_error("action must be (d, c), a tuple or list: a maneuver index and 4 parameters, not " +
                           pythonRepr(action));
    if (episodes_ == 0) throw py::value_error("no episode has begun: call reset() before step()");
    if (env_->done()) throw py::value_error("the episode has ended: call reset() first");
    const auvlab::StepResult r = env_->step(toAction(py::tuple(action), clip));
    if (recording_) frames_.append(*env_, &r);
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
    return py::make_tuple(toArray(*r.observation, float64_), r.reward.total(), terminated, truncated, info);
  }

  std::vector<std::string> observationNames() const { return env_->layout().names(); }

  static std::vector<std::string> maneuvers() {
    std::vector<std::string> out;
    out.reserve(auvlab::kManeuvers);
    for (int i = 0; i < auvlab::kManeuvers; ++i) out.emplace_back(auvlab::maneuverName(i));
    return out;
  }

  py::dict record() const { return recordDict(env_->record()); }
  bool done() const { return env_->done(); }
  TrackingEnv& env() { return *env_; }
  std::shared_ptr<const auvlab::SceneAssets> assets() const { return assets_; }

 private:
  auvlab::SceneConfig scene_;
  std::shared_ptr<const auvlab::SceneAssets> assets_;
  std::unique_ptr<TrackingEnv> env_;
  bool float64_ = false;
  bool recording_ = false;
  auvlab::EpisodeFrames frames_;  // recorded: the episode since the last reset
  std::uint64_t seed_ = 0;        // the episode's
  int episodes_ = 0;              // resets so far
};

/// The agent or learner `name` with `params` (values as the scene file's: str() of each).
auvlab::AgentConfig agentConfig(const std::string& name, const py::dict& params) {
  auvlab::AgentConfig config;
  config.name = name;
  for (const auto& [k, v] : params)
    config.params.push_back({py::str(k).cast<std::string>(), py::str(v).cast<std::string>(), {}});
  return config;
}

/// A built-in, planner or plugin agent by alias; with `checkpoint`, a learner acting greedily.
class PyAgent {
 public:
  static constexpr const char* kPythonName = "Agent";

  PyAgent(const std::string& name, const py::object& env, const py::dict& params,
          const std::string& checkpoint) {
    agent_ = auvlab::makeJobAgent(registry(), agentConfig(name, params),
                                  initialised<Env>(env, "env").assets(), checkpoint);
  }
  void beginEpisode(const py::object& env, std::uint64_t seed) {
    agent_->beginEpisode(initialised<Env>(env, "env").env(), seed);
  }
  py::tuple act(const py::object& env) { return fromAction(agent_->act(initialised<Env>(env, "env").env())); }

 private:
  std::unique_ptr<auvlab::Agent> agent_;
};

/// A learner plugin trained from Python: the calls `auvlab train` makes (run/trainer.cpp), one by one.
/// It acts on observations of the env it was made for (their dimension checked) and observes the
/// transitions a Python loop hands it; nothing reaches it from the env but its scene's observation layout.
class PyLearner {
 public:
  static constexpr const char* kPythonName = "Learner";

  PyLearner(const std::string& name, const py::object& env, const py::dict& params)
      : learner_(auvlab::makeJobLearner(registry(), agentConfig(name, params),
                                        initialised<Env>(env, "env").assets())),
        dim_(auvlab::presetLayout(initialised<Env>(env, "env").assets()->scene().observation.preset).dim()) {}

  std::string name() const { return learner_->name(); }
  int observationDim() const { return dim_; }
  void setTraining(bool training) { learner_->setTraining(training); }
  void beginEpisode(std::uint64_t seed) { learner_->beginEpisode(seed); }
  py::tuple act(const py::handle& obs) { return fromAction(learner_->act(observation(obs, "obs", obs_))); }

  /// The transition of one step, as Transition holds it: `terminated` a terminal state (bootstrap with 0),
  /// `truncated` the step limit; `action` as act() returned it (recorded unclamped, as `auvlab train` does).
  void observe(const py::handle& obs, const py::tuple& action, double reward, const py::handle& next_obs,
               bool terminated, bool truncated, bool overridden) {
    if (action.size() != 2) throw py::value_error("action must be (d, c): a maneuver index and 4 parameters");
    auvlab::Transition t;
    t.observation = &observation(obs, "obs", obs_);
    t.next_observation = &observation(next_obs, "next_obs", next_obs_);
    t.action.d = toManeuver(action[0]);
    t.action.c = rawParams(action[1]);
    t.reward = reward;
    t.terminal = terminated;
    t.truncated = truncated;
    t.overridden = overridden;
    learner_->observe(t);
  }
  int update() { return learner_->update(); }
  std::map<std::string, double> episodeStats() { return learner_->episodeStats(); }
  void save(const std::string& directory) const { learner_->save(directory); }
  void load(const std::string& directory) { learner_->load(directory); }

 private:
  std::unique_ptr<auvlab::Learner> learner_;
  int dim_;
  std::vector<double> obs_, next_obs_;  // the last ones handed over, reused

  /// `value` as dim_ doubles in `into` (a float32 observation is widened exactly).
  const std::vector<double>& observation(const py::handle& value, const char* what,
                                         std::vector<double>& into) const {
    const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
    if (!array || array.ndim() != 1 || array.size() != dim_)
      throw py::value_error(std::string(what) + " must be the env's observation: " + std::to_string(dim_) +
                            " numbers (a 1-D array), not " + pythonRepr(value));
    into.assign(array.data(), array.data() + dim_);
    return into;
  }
  /// The parameters c exactly as given (4 numbers; the learner chose them, so none is clamped).
  static std::array<double, auvlab::kActionParams> rawParams(const py::handle& c) {
    const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(c);
    if (!array || array.ndim() != 1 || array.size() != auvlab::kActionParams)
      throw py::value_error("c must hold 4 parameters (a sequence or 1-D array), not " + pythonRepr(c));
    std::array<double, auvlab::kActionParams> out{};
    std::copy(array.data(), array.data() + auvlab::kActionParams, out.begin());
    return out;
  }
};

/// threads - 1 worker threads that help the calling thread through a batch: run(n, f) calls f(i) once for
/// each i in [0, n), on the caller and the workers, and returns when every call has returned. The items
/// are split into one contiguous share per thread; each thread takes its own share's items in order
/// (an atomic cursor per share), then helps with the others'. On free cores that is a static partition
/// (each environment stays on one core); a worker the scheduler has not run yet (the cores are shared)
/// delays nothing: the caller takes its share's items as it would its own. The first exception (of the
/// lowest item) is rethrown once all calls are done. What an item computes must not depend on the
/// thread: VectorEnv's environments are independent, so their values are the same on any number.
///
/// Thread safety: run() from one thread at a time (the GIL released); the workers touch only the items.
class Pool {
 public:
  explicit Pool(int threads) : shares_(static_cast<std::size_t>(threads)) {
    errors_.resize(shares_.size());  // not in the init list: clang-tidy reads a vector of errors as a throw
    for (std::size_t k = 1; k < shares_.size(); ++k) workers_.emplace_back([this, k] { loop(k); });
  }
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }

  template <class F>
  void run(std::size_t n, const F& f) {
    {
      std::lock_guard<std::mutex> lock(mutex_);  // no worker is active between two runs (see below)
      const std::size_t t = shares_.size();
      for (std::size_t k = 0; k < t; ++k) {
        shares_[k].next.store(k * n / t, std::memory_order_relaxed);
        shares_[k].end = (k + 1) * n / t;
      }
      item_ = [](const void* fn, std::size_t i) { (*static_cast<const F*>(fn))(i); };
      fn_ = &f;
      ++generation_;
    }
    wake_.notify_all();
    work(0);
    spinWhile([this] { return active_.load(std::memory_order_acquire) != 0; });
    std::unique_lock<std::mutex> lock(mutex_);
    // A worker is active from taking the task (under the lock) to having run its last item; one that
    // wakes after this wait finds fn_ null and goes back to sleep, so none ever runs a finished task.
    idle_.wait(lock, [this] { return active_ == 0; });
    fn_ = nullptr;
    Error first;
    for (auto& e : errors_) {
      if (e.what && (!first.what || e.item < first.item)) first = e;
      e = Error{};
    }
    if (first.what) std::rethrow_exception(first.what);
  }

 private:
  struct alignas(64) Share {  // a cache line each: the threads' cursors do not share one
    std::atomic<std::size_t> next{0};
    std::size_t end = 0;
  };
  struct Error {
    std::size_t item = 0;
    std::exception_ptr what;
  };

  /// Thread k's part of a run: its own share's items, then what is left of the others'.
  void work(std::size_t k) {
    const std::size_t t = shares_.size();
    for (std::size_t j = 0; j < t; ++j) {
      Share& s = shares_[(k + j) % t];
      for (std::size_t i = s.next.fetch_add(1, std::memory_order_relaxed); i < s.end;
           i = s.next.fetch_add(1, std::memory_order_relaxed)) {
        try {
          item_(fn_, i);
        } catch (...) {
          if (!errors_[k].what || i < errors_[k].item) errors_[k] = Error{i, std::current_exception()};
        }
      }
    }
  }

  /// Spins while `busy()` for at most kSpin before the caller blocks: a worker woken from a futex
  /// starts tens of microseconds late (about 23 us measured), as long as a small batch's share takes (8
  /// environments: about 4 x 15 us), while the next step of a vector env comes a few microseconds after
  /// the last. The spin pauses the core (cpuRelax) and makes no system call: a sched_yield gives the
  /// core away for a whole time slice where the scheduler has nothing else to run on it (about 4 ms
  /// measured under a sandboxing kernel), which would turn the spin into a sleep.
  template <class Busy>
  static void spinWhile(const Busy& busy) {
    constexpr auto kSpin = std::chrono::microseconds(200);
    const auto until = std::chrono::steady_clock::now() + kSpin;
    while (busy() && std::chrono::steady_clock::now() < until) cpuRelax();
  }

  static void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield" ::: "memory");  // the instruction (a hint to the core), not the system call
#endif
  }

  void loop(std::size_t k) {
    std::uint64_t seen = 0;
    for (;;) {
      spinWhile([&] { return generation_.load(std::memory_order_acquire) == seen && !stop_.load(); });
      {
        // A spinning worker sees the new generation while the caller still holds the mutex (it
        // publishes the task under it, for a fraction of a microsecond): blocking on the mutex there
        // would cost a futex wake, so the worker spins on try_lock first.
        std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
        spinWhile([&] { return !lock.try_lock(); });
        if (!lock.owns_lock()) lock.lock();
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        if (!fn_) continue;  // woke after that run had finished without it
        ++active_;
      }
      work(k);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (--active_ == 0) idle_.notify_one();
      }
    }
  }

  std::vector<Share> shares_;
  std::vector<Error> errors_;  // one per thread
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  void (*item_)(const void*, std::size_t) = nullptr;  // calls the task fn_ on an item
  const void* fn_ = nullptr;                          // the running task; null between runs
  // Written under mutex_, atomic so that the spinning threads may read them without it.
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> active_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

/// NUM_ENVS environments of one scene (one SceneAssets shared, read only), stepped on native threads with
/// the GIL released (TrackingEnv: one thread each at a time; Pool above). Autoreset is Gymnasium's "next
/// step": an environment whose episode ended is reset by the next step() with the seed given for it,
/// its action ignored, reward 0 and neither terminated nor truncated. The Python class auvlab.VectorEnv
/// (python/auvlab/vector.py) holds the environments' seed generators (a step calls it for the seed of each
/// environment it resets) and adds Gymnasium's vector API.
///
/// A step touches no Python object per environment: the actions are checked from the arrays' memory,
/// the result arrays are allocated once per step (a caller may keep them) and written by the threads
/// that step the environments; the actions' buffer is the object's own, reused.
class VectorEnv {
 public:
  static constexpr const char* kPythonName = "VectorEnv";
  using Seeds = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>;

  VectorEnv(const std::string& scene_file, const py::dict& overrides, int num_envs, int threads, bool float64)
      : scene_(auvlab::loadScene(scene_file, overrideArgs(overrides))),
        assets_(auvlab::SceneAssets::build(scene_, registry().collisionFactory(scene_.collision.backend))),
        float64_(float64) {
    if (num_envs < 1) throw py::value_error("num_envs = " + std::to_string(num_envs) + " must be at least 1");
    if (threads < 1) throw py::value_error("threads = " + std::to_string(threads) + " must be at least 1");
    threads_ = std::min(threads, num_envs);
    for (int i = 0; i < num_envs; ++i) envs_.push_back(std::make_unique<TrackingEnv>(assets_));
    if (threads_ > 1) pool_ = std::make_unique<Pool>(threads_);
    ended_.assign(static_cast<std::size_t>(num_envs), 1);
    actions_.resize(static_cast<std::size_t>(num_envs));
    dim_ = envs_.front()->layout().dim();
    termination_names_.emplace_back("none");  // code -1: an environment reset
    for (const std::string& name : terminationNames()) termination_names_.emplace_back(name);
  }

  int numEnvs() const { return static_cast<int>(envs_.size()); }
  int threads() const { return threads_; }
  std::vector<std::string> observationNames() const { return envs_.front()->layout().names(); }

  /// The termination names by code (Termination's order).
  static std::vector<std::string> terminationNames() {
    std::vector<std::string> out;
    for (auto t : {auvlab::Termination::None, auvlab::Termination::Success, auvlab::Termination::Collision,
                   auvlab::Termination::OutOfBounds, auvlab::Termination::StepLimit})
      out.emplace_back(auvlab::terminationName(t));
    return out;
  }

  /// Resets every environment, env i with seeds[i]; returns the (N, dim) observations.
  py::array reset(const Seeds& seeds) {
    requireSize(static_cast<std::size_t>(seeds.size()), "seeds");
    const std::uint64_t* seed = seeds.data();
    Observations obs(*this);
    {
      py::gil_scoped_release release;
      parallel([&](std::size_t i) {
        envs_[i]->reset(seed[i]);
        obs.write(i, *envs_[i]);
      });
    }
    std::fill(ended_.begin(), ended_.end(), 0);
    started_ = true;
    return obs.array;
  }

  /// One step of every environment: (obs, rewards, terminated, truncated, infos), infos as Gymnasium's
  /// vector envs give them: "termination" (the name of each episode's end, "running" while it goes on,
  /// "none" for an environment reset this step) masked by "_termination", "seed" (each episode started)
  /// masked by "_seed". An environment whose episode ended at the last step is reset instead, with the seed
  /// draw(i) returns (called, the GIL held, only for those environments: once per episode).
  py::tuple step(const py::object& d, const py::object& c, bool clip, const py::object& draw) {
    if (!started_) throw py::value_error("no episode has begun: call reset() before step()");
    checkActions(d, c, clip);
    StepArrays out(*this);
    drawResetSeeds(draw, out);
    {
      py::gil_scoped_release release;
      parallel([&](std::size_t i) { stepOne(i, out); });
    }
    return py::make_tuple(out.obs.array, out.rewards, out.terminated, out.truncated, out.infos(*this));
  }

 private:
  /// The (N, dim) observation array of one reset or step, float32 or float64, written row by row by
  /// the threads (each row by the thread that stepped its environment).
  struct Observations {
    explicit Observations(const VectorEnv& v)
        : array(v.float64_ ? py::array(py::array_t<double>(v.shape()))
                           : py::array(py::array_t<float>(v.shape()))),
          data(array.mutable_data()),
          dim(v.dim_),
          float64(v.float64_) {}
    void write(std::size_t i, const TrackingEnv& env) const {
      const double* o = env.observation().data();
      if (float64) {
        std::copy_n(o, dim, static_cast<double*>(data) + i * dim);
      } else {
        float* dst = static_cast<float*>(data) + i * dim;
        for (std::size_t k = 0; k < dim; ++k) dst[k] = static_cast<float>(o[k]);
      }
    }
    py::array array;
    void* data;
    std::size_t dim;
    bool float64;
  };

  /// What one step returns, allocated once per step (a caller may keep the arrays) and written by the
  /// threads that step the environments, env i's entries by env i's thread.
  struct StepArrays {
    explicit StepArrays(const VectorEnv& v)
        : obs(v),
          rewards(v.count()),
          terminated(v.count()),
          truncated(v.count()),
          not_reset(v.count()),
          reset_now(v.count()),
          seeds(v.count()),
          reward(rewards.mutable_data()),
          term(terminated.mutable_data()),
          trunc(truncated.mutable_data()),
          stepped(not_reset.mutable_data()),
          reset(reset_now.mutable_data()),
          seed(seeds.mutable_data()),
          codes(v.envs_.size()) {}
    /// The infos dict; "termination" holds the names of the step's codes (an object array).
    py::dict infos(const VectorEnv& v) const {
      py::array names(py::dtype("O"), std::vector<py::ssize_t>{v.count()});
      auto** slot = static_cast<PyObject**>(names.mutable_data());
      for (std::size_t i = 0; i < codes.size(); ++i) {
        PyObject* name = v.termination_names_[static_cast<std::size_t>(codes[i] + 1)].ptr();
        Py_INCREF(name);
        Py_XDECREF(slot[i]);  // numpy fills a new object array with None or leaves it null
        slot[i] = name;
      }
      py::dict infos;
      infos["termination"] = names;
      infos["_termination"] = not_reset;
      infos["seed"] = seeds;
      infos["_seed"] = reset_now;
      return infos;
    }
    Observations obs;
    py::array_t<double> rewards;
    py::array_t<bool> terminated, truncated, not_reset, reset_now;
    py::array_t<std::uint64_t> seeds;
    double* reward;
    bool *term, *trunc, *stepped, *reset;
    std::uint64_t* seed;
    std::vector<std::int8_t> codes;  // Termination's code, -1 for an environment reset
  };

  /// The seeds of the environments that reset this step (draw(i), a Python call), 0 for the others.
  void drawResetSeeds(const py::object& draw, StepArrays& out) const {
    for (std::size_t i = 0; i < envs_.size(); ++i) {
      out.reset[i] = ended_[i] != 0;
      out.stepped[i] = !out.reset[i];
      out.seed[i] = out.reset[i] ? draw(i).cast<std::uint64_t>() : 0;
    }
  }

  /// Env i's part of a step, on the thread that runs it: the reset after an episode's end (its action
  /// ignored) or the step.
  void stepOne(std::size_t i, StepArrays& out) {
    TrackingEnv& env = *envs_[i];
    if (out.reset[i]) {
      env.reset(out.seed[i]);
      out.reward[i] = 0.0;
      out.term[i] = out.trunc[i] = false;
      out.codes[i] = -1;
    } else {
      const auvlab::StepResult r = env.step(actions_[i]);
      out.reward[i] = r.reward.total();
      out.trunc[i] = r.termination == auvlab::Termination::StepLimit;
      out.term[i] = r.done && !out.trunc[i];
      out.codes[i] = static_cast<std::int8_t>(r.termination);
    }
    ended_[i] = out.term[i] || out.trunc[i];
    out.obs.write(i, env);
  }

  py::ssize_t count() const { return static_cast<py::ssize_t>(envs_.size()); }

  std::vector<py::ssize_t> shape() const {
    return {static_cast<py::ssize_t>(envs_.size()), static_cast<py::ssize_t>(dim_)};
  }

  void requireSize(std::size_t got, const char* what) const {
    if (got != envs_.size())
      throw py::value_error(std::string(what) + " must hold " + std::to_string(envs_.size()) +
                            " values, not " + std::to_string(got));
  }

  /// The actions of the environments that step (not those reset this step: their actions are
  /// ignored) checked and copied into actions_; a ValueError names the environment and the parameter.
  void checkActions(const py::object& d, const py::object& c, bool clip) {
    const std::size_t n = envs_.size();
    const py::array d_any = py::array::ensure(d);  // its own dtype: a float or bool d is refused, not cast
    if (!d_any || d_any.ndim() != 1 || static_cast<std::size_t>(d_any.size()) != n)
      throw py::value_error("d must be " + std::to_string(n) + " maneuver indices, not " + pythonRepr(d));
    if (const char kind = d_any.dtype().kind(); kind != 'i' && kind != 'u')
      throw py::type_error("d must be " + std::to_string(n) + " maneuver indices of an integer dtype, not " +
                           pythonRepr(d_any.dtype()) + " values");
    const auto ds = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(d_any);
    const auto cs = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(c);
    if (!cs || cs.ndim() != 2 || static_cast<std::size_t>(cs.shape(0)) != n ||
        cs.shape(1) != auvlab::kActionParams)
      throw py::value_error("c must be a (" + std::to_string(n) + ", 4) array of parameters, not " +
                            pythonRepr(c));
    const long long* d_i = ds.data();
    const double* c_i = cs.data();
    for (std::size_t i = 0; i < n; ++i, c_i += auvlab::kActionParams) {
      if (ended_[i]) continue;
      try {
        actions_[i].d = checkedManeuver(d_i[i], [&] { return std::to_string(d_i[i]); });
        actions_[i].c = checkedParams(c_i, clip);
      } catch (const py::value_error& e) {
        throw py::value_error("env " + std::to_string(i) + ": " + e.what());
      }
    }
  }

  /// f(i) for every environment, on threads_ threads (Pool).
  template <class F>
  void parallel(const F& f) {
    if (!pool_) {
      for (std::size_t i = 0; i < envs_.size(); ++i) f(i);
      return;
    }
    pool_->run(envs_.size(), f);
  }

  auvlab::SceneConfig scene_;
  std::shared_ptr<const auvlab::SceneAssets> assets_;
  std::vector<std::unique_ptr<TrackingEnv>> envs_;
  std::vector<std::uint8_t> ended_;  // env i's episode ended: the next step resets it
  bool started_ = false;             // reset() has run: a step before it is refused
  std::vector<HybridAction> actions_;
  std::vector<py::str> termination_names_;  // by code + 1
  std::size_t dim_ = 0;
  int threads_ = 1;
  bool float64_ = false;
  std::unique_ptr<Pool> pool_;  // last: its threads stop before the environments go
};
}  // namespace

PYBIND11_MODULE(_auvlab, m) {
  m.doc() = "auvlab: collision-aware AUV tracking environment (C++), with Gymnasium-style semantics";
  py::register_exception<auvlab::ConfigError>(m, "ConfigError", PyExc_ValueError);
  m.def("episode_seed", &auvlab::episodeSeed, py::arg("seed"), py::arg("index"),
        "the seed `auvlab run --seed SEED` gives episode INDEX");
  py::class_<Env>(m, "Env")
      .def(py::init<const std::string&, const py::dict&, bool>(), py::arg("scene"),
           py::arg("overrides") = py::dict(), py::kw_only(), py::arg("float64") = false)
      .def("reset", method(&Env::reset), py::arg("seed"), "start an episode; returns (obs, info)")
      .def("step", method(&Env::step), py::arg("action"), py::kw_only(), py::arg("clip") = false,
           "apply (d, c), a tuple or list; returns (obs, reward, terminated, truncated, info). A parameter "
           "outside [-1, 1] or not finite is a ValueError naming it, or clamped into [-1, 1] with clip=True "
           "(NaN is refused either way)")
      .def_property_readonly("observation_names", method(&Env::observationNames),
                             "the observation's features, in order")
      .def_property_readonly_static("maneuvers", [](const py::object&) { return Env::maneuvers(); })
      .def("_require_init", method(&Env::requireInit))
      .def("_scene_state", method(&Env::sceneState))
      .def("_set_recording", method(&Env::setRecording))
      .def("_track", method(&Env::track))
      .def("_view_json", method(&Env::viewJson))
      .def("_write_view", method(&Env::writeView), py::arg("path"))
      .def("_obstacle_triangles", method(&Env::obstacleTriangles))
      .def("record", method(&Env::record), "the episode so far, as episodes.csv")
      .def_property_readonly("done", method(&Env::done));
  py::class_<PyAgent>(m, "Agent")
      .def(py::init<const std::string&, const py::object&, const py::dict&, const std::string&>(),
           py::arg("name"), py::arg("env"), py::arg("params") = py::dict(), py::arg("checkpoint") = "")
      .def("begin_episode", method(&PyAgent::beginEpisode), py::arg("env"), py::arg("seed"))
      .def("act", method(&PyAgent::act), py::arg("env"), "the agent's action (d, c) in env's current state");
  py::class_<PyLearner>(m, "Learner")
      .def(py::init<const std::string&, const py::object&, const py::dict&>(), py::arg("name"),
           py::arg("env"), py::arg("params") = py::dict(),
           "a learner plugin by alias for env's scene, its parameters as agent.params (training mode)")
      .def_property_readonly("name", method(&PyLearner::name))
      .def_property_readonly("observation_dim", method(&PyLearner::observationDim))
      .def("set_training", method(&PyLearner::setTraining), py::arg("training"),
           "True: explore and learn; False: greedy (epsilon 0, no action noise)")
      .def("begin_episode", method(&PyLearner::beginEpisode), py::arg("seed"),
           "an episode seeded `seed` begins (after env.reset): recurrent state starts again")
      .def("act", method(&PyLearner::act), py::arg("obs"), "the action (d, c) for an observation")
      .def("observe", method(&PyLearner::observe), py::arg("obs"), py::arg("action"), py::arg("reward"),
           py::arg("next_obs"), py::arg("terminated"), py::arg("truncated"), py::kw_only(),
           py::arg("overridden") = false, "one step's transition, as env.step returned it")
      .def("update", method(&PyLearner::update), "one optimization step when due; the gradient updates done")
      .def("episode_stats", method(&PyLearner::episodeStats),
           "the statistics of the episode just finished (episodes.csv's learner columns); call once per "
           "episode")
      .def("save", method(&PyLearner::save), py::arg("directory"), "everything needed to continue exactly")
      .def("load", method(&PyLearner::load), py::arg("directory"));
  py::class_<VectorEnv>(m, "VectorEnv")
      .def(py::init<const std::string&, const py::dict&, int, int, bool>(), py::arg("scene"),
           py::arg("overrides"), py::arg("num_envs"), py::arg("threads"), py::arg("float64"))
      .def_property_readonly("num_envs", method(&VectorEnv::numEnvs))
      .def_property_readonly("threads", method(&VectorEnv::threads))
      .def_property_readonly("observation_names", method(&VectorEnv::observationNames))
      .def("_require_init", method(&VectorEnv::numEnvs))
      .def("_reset", method(&VectorEnv::reset), py::arg("seeds"))
      .def("_step", method(&VectorEnv::step), py::arg("d"), py::arg("c"), py::arg("clip"), py::arg("draw"));
}
