#include "auvlab/run/episode_runner.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvlab/common/file_io.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/run/compute_kernels.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/run/run_directory.h"
#include "auvlab/scene/scene_config.h"
#include "auvlab/scene/scene_loader.h"

#ifndef AUVLAB_VERSION
#define AUVLAB_VERSION "0.0.0"
#endif

namespace auvlab {
namespace fs = std::filesystem;

const std::vector<std::string>& episodeCsvColumns() {
  static const std::vector<std::string> columns = {"episode",          "return",           "steps",
                                                   "success",          "collision",        "out_of_bounds",
                                                   "targets_captured", "path_length_m",    "min_clearance_m",
                                                   "interventions",    "steps_overridden", "termination"};
  return columns;
}

std::string episodeCsvRow(const EpisodeRecord& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d,%.6f,%d,%d,%d,%d,%d,%.4f,%.4f,%d,%d,%s", r.episode, r.ret, r.steps,
                r.success, r.collision, r.out_of_bounds, r.targets_captured, r.path_length_m,
                r.min_clearance_m, r.interventions, r.steps_overridden, terminationName(r.termination));
  return buf;
}

std::string episodeCsvHeader() {
  std::string s;
  for (const auto& x : episodeCsvColumns()) s += (s.empty() ? "" : ",") + x;
  return s;
}

namespace {

Termination terminationFromName(const std::string& s) {
  for (Termination t : {Termination::None, Termination::Success, Termination::Collision,
                        Termination::OutOfBounds, Termination::StepLimit})
    if (s == terminationName(t)) return t;
  return Termination::None;
}

/// Trajectory CSV of one episode, kept in memory and written whole when the episode ends (before its
/// row), so that every row of episodes.csv names a complete trajectory file.
class TrajectoryWriter {
 public:
  TrajectoryWriter(std::string path, int targets) : path_(std::move(path)) {
    out_ << "step,time_s,x,y,z,yaw,pitch,vx,vy,vz,speed_setpoint";
    for (int i = 0; i < targets; ++i)
      out_ << ",t" << i << "_x,t" << i << "_y,t" << i << "_z,t" << i << "_captured";
    out_ << ",d,c0,c1,c2,c3,r_d,r_g,r_c,r_b,clearance_m\n";
  }
  void write(const TrackingEnv& env, const HybridAction* a, const StepResult* r) {
    const VehicleState& x = env.vehicle();
    char buf[512];
    std::snprintf(buf, sizeof buf, "%d,%.3f,%.4f,%.4f,%.4f,%.5f,%.5f,%.4f,%.4f,%.4f,%.3f", env.stepCount(),
                  env.time(), x.p_W.x(), x.p_W.y(), x.p_W.z(), x.yaw, x.pitch, x.v_W.x(), x.v_W.y(),
                  x.v_W.z(), env.execution().speedSetpoint());
    out_ << buf;
    for (const auto& t : env.targets()) {
      std::snprintf(buf, sizeof buf, ",%.4f,%.4f,%.4f,%d", t.p_W.x(), t.p_W.y(), t.p_W.z(), t.captured);
      out_ << buf;
    }
    const HybridAction none;
    const HybridAction& act = a ? *a : none;
    const RewardTerms rt = r ? r->reward : RewardTerms{};
    const double clearance =
        r ? r->clearance_m : std::min(env.surroundings().clearance(), env.scene().sensing.range_m);
    std::snprintf(buf, sizeof buf, ",%d,%.5f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.4f\n", a ? act.d : -1,
                  act.c[0], act.c[1], act.c[2], act.c[3], rt.distance, rt.goal, rt.collision, rt.boundary,
                  clearance);
    out_ << buf;
  }
  /// Writes the file (atomically: a stop leaves no file or the whole one; a link at its name is
  /// replaced, not written through). ConfigError naming it when it cannot be written.
  void finish() const { writeFileAtomic(path_, out_.str(), Durability::AtomicOnly); }

 private:
  std::string path_;
  std::ostringstream out_;
};

}  // namespace

EpisodeRecord parseEpisodeCsvRow(const std::string& line, const std::string& file, int line_no) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  if (f.size() < episodeCsvColumns().size())
    throw ConfigError(SourceLocation{file, line_no, 1},
                      "malformed row (" + std::to_string(f.size()) + " fields)");
  EpisodeRecord r;
  try {
    r.episode = std::stoi(f[0]);
    r.ret = std::stod(f[1]);
    r.steps = std::stoi(f[2]);
    r.success = f[3] == "1";
    r.collision = f[4] == "1";
    r.out_of_bounds = f[5] == "1";
    r.targets_captured = std::stoi(f[6]);
    r.path_length_m = std::stod(f[7]);
    r.min_clearance_m = std::stod(f[8]);
    r.interventions = std::stoi(f[9]);
    r.steps_overridden = std::stoi(f[10]);
    r.termination = terminationFromName(f[11]);
  } catch (const std::exception&) {
    throw ConfigError(SourceLocation{file, line_no, 1}, "malformed row");
  }
  return r;
}

std::uint64_t episodeSeed(std::uint64_t seed, int index) {
  return Rng::derive(seed, "episode/" + std::to_string(index));
}

EpisodeRecord runEpisode(TrackingEnv& env, Agent& agent, std::uint64_t seed, int index,
                         const StepHooks& hooks) {
  const std::uint64_t s = episodeSeed(seed, index);
  env.reset(s);
  agent.beginEpisode(env, s);
  while (!env.done()) {
    if (hooks.before) hooks.before(env);
    const HybridAction a = agent.act(env);
    const StepResult r = env.step(a);
    if (hooks.after) hooks.after(a, r);
  }
  EpisodeRecord rec = env.record();
  rec.episode = index;
  agent.fillRecord(rec);
  agent.endEpisode(rec);
  return rec;
}

RunSummary summarize(const std::vector<EpisodeRecord>& records) {
  RunSummary s;
  s.episodes = static_cast<int>(records.size());
  if (records.empty()) return s;
  double steps_total = 0, overridden = 0;
  for (const auto& r : records) {
    s.success_rate += r.success;
    s.collision_rate += r.collision;
    s.out_of_bounds_rate += r.out_of_bounds;
    s.mean_return += r.ret;
    s.mean_path_length_m += r.path_length_m;
    s.mean_steps += r.steps;
    s.mean_targets_captured += r.targets_captured;
    s.mean_min_clearance_m += r.min_clearance_m;
    steps_total += r.steps;
    overridden += r.steps_overridden;
  }
  const double n = static_cast<double>(records.size());
  for (double* v : {&s.success_rate, &s.collision_rate, &s.out_of_bounds_rate, &s.mean_return,
                    &s.mean_path_length_m, &s.mean_steps, &s.mean_targets_captured, &s.mean_min_clearance_m})
    *v /= n;
  s.intervention_rate = steps_total > 0 ? overridden / steps_total : 0.0;
  return s;
}

SceneConfig jobScene(const RunOptions& o) {
  SceneConfig scene = loadScene(o.scene_file, o.overrides);
  if (!o.agent.empty()) scene.agent.name = o.agent;
  if (!o.supervisor.empty()) {
    scene.supervisor.enabled = true;
    scene.supervisor.planner = o.supervisor;
  }
  if (scene.supervisor.enabled) warnSupervisorPreconditions(scene, o.overrides);
  return scene;
}

namespace {

/// The identity of a run (what --resume must match): the resolved scene and the run's options.
YAML::Node runIdentity(const RunOptions& o, const SceneConfig& scene) {
  YAML::Node config(YAML::NodeType::Map);
  config["scene"] = writeConfig(scene);
  YAML::Node run(YAML::NodeType::Map);
  run["command"] = "run";
  run["scene_file"] = fs::absolute(o.scene_file).string();
  run["agent"] = scene.agent.name;
  run["supervisor"] = scene.supervisor.enabled ? scene.supervisor.planner : std::string("off");
  run["seed"] = o.seed;
  YAML::Node overrides(YAML::NodeType::Sequence);
  for (const auto& s : o.overrides) overrides.push_back(s);
  run["overrides"] = overrides;
  run["checkpoint"] = o.checkpoint;
  if (o.first_episode > 0) run["first_episode"] = o.first_episode;  // absent otherwise: older identities hold
  config["run"] = run;
  return config;
}

/// The rows a resumed run keeps: every complete row of `csv`; a row cut by a crash (no newline) is
/// dropped, to be rerun, and the file is cut back to the kept rows.
std::vector<EpisodeRecord> keepCompleteRows(const fs::path& csv) {
  std::vector<EpisodeRecord> records;
  const std::string text = readTextFile(csv.string());
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);  // header
  int line_no = 1;
  std::size_t consumed = line.size() + 1;
  while (std::getline(ss, line)) {
    ++line_no;
    if (consumed + line.size() >= text.size() && text.back() != '\n') break;
    consumed += line.size() + 1;
    if (!line.empty()) records.push_back(parseEpisodeCsvRow(line, csv.string(), line_no));
  }
  writeFileAtomic(csv.string(), text.substr(0, std::min(consumed, text.size())));
  return records;
}

std::string runSummaryJson(const RunSummary& s, const SceneConfig& scene, std::uint64_t seed, int dim) {
  nlohmann::json j;
  j["episodes"] = s.episodes;
  j["agent"] = scene.agent.name;
  j["supervisor"] = scene.supervisor.enabled ? scene.supervisor.planner : std::string("off");
  j["scene"] = scene.name;
  j["seed"] = seed;
  j["success_rate"] = s.success_rate;
  j["collision_rate"] = s.collision_rate;
  j["out_of_bounds_rate"] = s.out_of_bounds_rate;
  j["mean_return"] = s.mean_return;
  j["mean_path_length_m"] = s.mean_path_length_m;
  j["mean_steps"] = s.mean_steps;
  j["mean_targets_captured"] = s.mean_targets_captured;
  j["mean_min_clearance_m"] = s.mean_min_clearance_m;
  j["intervention_rate"] = s.intervention_rate;
  j["env_steps_per_second"] = s.env_steps_per_second;
  j["wall_time_s"] = s.wall_time_s;
  j["observation_dim"] = dim;
  j["git_revision"] = gitRevision();
  return j.dump(2) + "\n";
}

/// The episodes of a run after those `records` already holds, each row appended as it ends.
class RunLoop {
 public:
  RunLoop(const RunOptions& o, const RunDirectory& dir, TrackingEnv& env, Agent& agent, int targets)
      : o_(o), dir_(dir), env_(env), agent_(agent), targets_(targets) {}

  struct Work {
    long steps = 0;     // environment steps taken
    double wall_s = 0;  // and the time they took
  };
  /// Runs episodes records.size() .. o.episodes - 1.
  Work run(std::vector<EpisodeRecord>& records) {
    AppendOnlyFile rows(dir_.episodesCsv());
    start_ = last_report_ = std::chrono::steady_clock::now();
    first_index_ = std::max(o_.first_episode, static_cast<int>(records.size()));
    for (int i = first_index_; i < o_.episodes; ++i) {
      std::unique_ptr<TrajectoryWriter> traj = trajectoryWriter(i);
      StepHooks hooks;
      if (traj) hooks.after = [&](const HybridAction& a, const StepResult& r) { traj->write(env_, &a, &r); };
      const EpisodeRecord rec = runEpisode(env_, agent_, o_.seed, i, hooks);
      if (traj) traj->finish();  // the trajectory before the row that names it
      rows.append(episodeCsvRow(rec) + '\n');
      steps_ += rec.steps;
      records.push_back(rec);
      if (stopRequested() && i + 1 < o_.episodes)
        throw Interrupted("run stopped by a signal after episode " + std::to_string(i + 1) + " of " +
                          std::to_string(o_.episodes) + "; its rows are in " + dir_.episodesCsv().string() +
                          ", --resume continues");
      report(i, rec, records);
    }
    return {steps_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count()};
  }

 private:
  std::unique_ptr<TrajectoryWriter> trajectoryWriter(int episode) const {
    if (!o_.trajectories) return nullptr;
    char name[64];
    std::snprintf(name, sizeof name, "episode_%05d.csv", episode);
    return std::make_unique<TrajectoryWriter>((dir_.path() / "trajectories" / name).string(), targets_);
  }

  void report(int i, const EpisodeRecord& rec, const std::vector<EpisodeRecord>& records) {
    const auto now = std::chrono::steady_clock::now();
    if (!o_.progress || (now - last_report_ <= std::chrono::seconds(2) && i + 1 != o_.episodes)) return;
    last_report_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const RunSummary s = summarize(records);
    const double rate = elapsed > 0 ? (i + 1 - first_index_) / elapsed : 0;  // episodes per second
    spdlog::info(
        "episode {}/{}  return {:.1f}  success {:.0f}%  collision {:.0f}%  {:.0f} steps/s  ETA {:.0f} s",
        i + 1, o_.episodes, rec.ret, 100 * s.success_rate, 100 * s.collision_rate,
        elapsed > 0 ? steps_ / elapsed : 0.0, rate > 0 ? (o_.episodes - i - 1) / rate : 0.0);
  }

  const RunOptions& o_;
  const RunDirectory& dir_;
  TrackingEnv& env_;
  Agent& agent_;
  int targets_;
  std::chrono::steady_clock::time_point start_, last_report_;
  int first_index_ = 0;
  long steps_ = 0;
};

}  // namespace

RunSummary runJob(const RunOptions& o, const PluginRegistry& registry) {
  SceneConfig scene = jobScene(o);
  if (!o.checkpoint.empty()) adoptCheckpointAgent(scene, o.checkpoint, o.agent);
  auto assets = SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
  std::unique_ptr<Agent> agent = makeJobAgent(registry, scene.agent, assets, o.checkpoint);
  if (o.episodes < 1) throw ConfigError("--episodes must be at least 1");
  if (o.out_dir.empty()) throw ConfigError("--out DIR is required");
  if (o.first_episode < 0 || o.first_episode >= o.episodes)
    throw ConfigError("--first-episode must be in [0, --episodes)");
  if (o.first_episode > 0 && o.resume)
    throw ConfigError("--first-episode replays episodes; it does not --resume");

  YAML::Node config = runIdentity(o, scene);
  const std::string identity = emitYaml(config);
  config["run"]["episodes"] = o.episodes;
  config["run"]["git_revision"] = gitRevision();
  config["run"]["openblas_kernels"] = blasKernels();
  config["run"]["dnnl_kernels"] = dnnlKernels();
  config["run"]["auvlab_version"] = AUVLAB_VERSION;

  const RunDirectory dir(o.out_dir,
                         {.kind = "run", .identity = identity, .resume = o.resume, .overwrite = o.overwrite});
  std::vector<EpisodeRecord> records;
  if (dir.resuming()) records = keepCompleteRows(dir.episodesCsv());
  if (o.trajectories) makeRealDirectory(dir.path() / "trajectories");
  dir.writeConfig(emitYaml(config));  // before the first row: a run stopped in between must still resume
  if (records.empty()) writeFileAtomic(dir.episodesCsv().string(), episodeCsvHeader() + "\n");

  TrackingEnv env(assets);
  const auto work = RunLoop(o, dir, env, *agent, scene.targets.count).run(records);
  RunSummary s = summarize(records);
  s.wall_time_s = work.wall_s;
  s.env_steps_per_second = work.wall_s > 0 ? static_cast<double>(work.steps) / work.wall_s : 0.0;
  dir.write("summary.json", runSummaryJson(s, scene, o.seed, env.layout().dim()));
  return s;
}

}  // namespace auvlab
