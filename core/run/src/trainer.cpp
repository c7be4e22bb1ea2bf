#include "auvlab/run/trainer.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "auvlab/common/file_io.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/learner_agent.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/run/compute_kernels.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/run/run_directory.h"
#include "auvlab/scene/scene_config.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/supervisor/supervisor.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
std::string checkpointName(int episodes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "ckpt-%06d", episodes);
  return buf;
}

/// True for the names this trainer gives its checkpoints (ckpt- and six or more digits), and only those:
/// a foreign folder in checkpoints/ (ckpt-old, ckpt-000100.bak) is neither counted nor removed.
bool isCheckpointName(const std::string& n) {
  return n.size() >= 11 && n.size() <= 23 && n.rfind("ckpt-", 0) == 0 &&
         n.find_first_not_of("0123456789", 5) == std::string::npos;
}

/// Removes all but the newest `keep` checkpoints (by episode), never `latest` itself nor one of the
/// `pinned` episodes. Called after `latest` names the new one, so a stop at any moment leaves the latest
/// checkpoint in place.
void pruneCheckpoints(const fs::path& ckpt_dir, const std::string& latest, int keep,
                      const std::vector<int>& pinned) {
  std::vector<std::pair<long long, std::string>> found;
  for (const auto& entry : fs::directory_iterator(ckpt_dir)) {
    const std::string n = entry.path().filename().string();
    if (entry.is_directory() && !entry.is_symlink() && isCheckpointName(n) &&
        std::find(pinned.begin(), pinned.end(), std::stoll(n.substr(5))) == pinned.end())
      found.emplace_back(std::stoll(n.substr(5)), n);
  }
  std::sort(found.begin(), found.end());
  for (std::size_t k = 0; k + static_cast<std::size_t>(keep) < found.size(); ++k)
    if (found[k].second != latest) fs::remove_all(ckpt_dir / found[k].second);
}

/// The learner's files of a checkpoint, in `dir`: a learner that cannot write them (a full disk) is a
/// ConfigError naming the folder, not an internal error; the checkpoint named latest stays in place.
void saveLearner(const Learner& learner, const fs::path& dir) {
  try {
    learner.save((dir / "learner").string());
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    throw ConfigError(SourceLocation{dir.string(), 0, 0},
                      std::string("cannot write the checkpoint: ") + e.what());
  }
}

/// Writes DIR/checkpoints/ckpt-<episodes> (in a temporary folder, synced, renamed) and names it latest.
void writeCheckpoint(const Learner& learner, const fs::path& ckpt_dir, int episodes,
                     const std::string& agent_name, const std::vector<std::string>& features, int keep,
                     const std::vector<int>& pinned) {
  const std::string name = checkpointName(episodes);
  const fs::path tmp = ckpt_dir / (name + ".tmp");
  fs::remove_all(tmp);
  saveLearner(learner, tmp);
  sealCheckpoint(tmp, episodes, agent_name, features);  // manifest.json with every file's checksum
  syncTree(tmp);  // on disk before it is renamed into place and named by `latest`
  fs::remove_all(ckpt_dir / name);
  fs::rename(tmp, ckpt_dir / name);
  syncDirectory(ckpt_dir);
  writeFileAtomic((ckpt_dir / "latest").string(), name);
  pruneCheckpoints(ckpt_dir, name, keep, pinned);
}

/// Success of the last (up to) 100 rows of an episodes.csv text, oldest first: a resumed run's
/// "success over the last 100 episodes" then counts the episodes before the resume too.
std::vector<int> recentSuccess(const std::string& csv_text, const std::string& file) {
  std::stringstream ss(csv_text);
  std::string line;
  std::getline(ss, line);  // header
  std::vector<int> out;
  for (int line_no = 2; std::getline(ss, line); ++line_no)
    out.push_back(parseEpisodeCsvRow(line, file, line_no).success);
  if (out.size() > 100) out.erase(out.begin(), out.end() - 100);
  return out;
}
}  // namespace

namespace {
/// The learner's half of a training step: it observes the executed transition, flagged when the
/// supervisor replaced its action, then updates. Returns the number of gradient updates done.
int learnFromStep(Learner& learner, const SupervisedAgent* shield, const std::vector<double>& observation,
                  const HybridAction& executed, const StepResult& r) {
  Transition t;
  t.observation = &observation;
  t.action = executed;
  t.overridden = shield && shield->lastActionOverridden();
  // The supervisor's hold is recorded as its equal, accelerate by 0 (a learner without a hold maneuver
  // can store that); the learner's own actions are recorded as they are (its policy chose them).
  if (t.overridden && t.action.d == static_cast<int>(Maneuver::Hold))
    t.action = HybridAction{static_cast<int>(Maneuver::Accelerate), {}};
  t.reward = r.reward.total();
  t.next_observation = r.observation;
  t.truncated = r.termination == Termination::StepLimit;
  t.terminal = r.done && !t.truncated;
  learner.observe(t);
  return learner.update();
}
}  // namespace

namespace {
/// What makes a step a training step, in runEpisode's hooks and in trainingStep alike: the agent that
/// acts (the supervisor when shielded, else the learner), the observation before the step, and the
/// learner learning from the step after it. `observation` is the caller's, to reuse its storage.
class LearningStep {
 public:
  LearningStep(Learner& learner, SupervisedAgent* shield, std::vector<double>& observation)
      : learner_(learner), as_agent_(learner), shield_(shield), observation_(observation) {}
  Agent& actor() { return shield_ ? static_cast<Agent&>(*shield_) : as_agent_; }
  void before(const TrackingEnv& env) { observation_ = env.observation(); }
  /// Returns the number of gradient updates done.
  int after(const HybridAction& executed, const StepResult& r) {
    return learnFromStep(learner_, shield_, observation_, executed, r);
  }

 private:
  Learner& learner_;
  LearnerAgent as_agent_;  // the learner as the actor when unshielded
  SupervisedAgent* shield_;
  std::vector<double>& observation_;
};
}  // namespace

int trainingStep(TrackingEnv& env, Learner& learner, std::vector<double>& scratch) {
  return trainingStep(env, learner, nullptr, scratch);
}

int trainingStep(TrackingEnv& env, Learner& learner, SupervisedAgent* shield, std::vector<double>& scratch) {
  LearningStep step(learner, shield, scratch);
  step.before(env);
  const HybridAction a = step.actor().act(env);
  return step.after(a, env.step(a));
}

namespace {

/// Where a training run starts: the episodes its latest checkpoint covers, and the rows kept.
struct TrainStart {
  int done = 0;
  std::string header;               // episodes.csv's header, when rows are kept
  std::vector<int> recent_success;  // the kept rows' last 100
};

/// A resumed run continues from its latest checkpoint (verified, then loaded into `learner`); the table
/// keeps the header and the rows the checkpoint covers, later rows are rerun identically. Before the
/// first checkpoint nothing is kept: episode 0 writes the header again (a kill may have cut it).
TrainStart resumeTraining(const RunDirectory& dir, Learner& learner) {
  TrainStart start;
  const fs::path ckpt_dir = dir.path() / "checkpoints", csv = dir.episodesCsv();
  const std::string latest = readTextFile((ckpt_dir / "latest").string());
  if (!latest.empty()) {
    start.done = verifyCheckpoint(ckpt_dir / latest);  // before any learner state changes
    learner.load((ckpt_dir / latest / "learner").string());
  }
  std::stringstream ss(readTextFile(csv.string()));
  std::string line, kept;
  if (start.done > 0) {
    std::getline(ss, start.header);
    kept = start.header + "\n";
    for (int i = 0; i < start.done && std::getline(ss, line); ++i) kept += line + "\n";
  }
  writeFileAtomic(csv.string(), kept);
  start.recent_success = recentSuccess(kept, csv.string());
  spdlog::info("resuming {} from checkpoint {} ({} episodes done)", dir.path().string(),
               latest.empty() ? "-" : latest, start.done);
  return start;
}

/// The episodes of a training run from `start.done` on: each one through runEpisode with the learner
/// learning from every step, its row appended, a checkpoint at the cadence and when stopped.
class TrainLoop {
 public:
  TrainLoop(const TrainOptions& o, const RunDirectory& dir, const std::string& agent_name,
            std::vector<std::string> features, Learner& learner, SupervisedAgent* shield)
      : o_(o),
        dir_(dir),
        agent_name_(agent_name),
        features_(std::move(features)),
        learner_(learner),
        shield_(shield) {}

  TrainSummary run(TrackingEnv& env, TrainStart start) {
    start_ = last_report_ = std::chrono::steady_clock::now();
    first_ = start.done;
    header_ = start.header;
    recent_success_ = std::move(start.recent_success);
    learner_.setTraining(true);
    AppendOnlyFile rows(dir_.episodesCsv());
    std::vector<double> observation;
    LearningStep step(learner_, shield_, observation);
    StepHooks hooks;
    hooks.before = [&](const TrackingEnv& e) { step.before(e); };
    hooks.after = [&](const HybridAction& a, const StepResult& r) {
      updates_ += step.after(a, r);
      ++steps_;
    };
    for (int i = first_; i < o_.episodes; ++i) {
      try {
        const EpisodeRecord rec = runEpisode(env, step.actor(), o_.seed, i, hooks);
        rows.append(row(i, rec, learner_.episodeStats()) + "\n");
        afterEpisode(i, rec);
      } catch (const ConfigError&) {
        throw;
      } catch (const Interrupted&) {
        throw;
      } catch (const std::exception& e) {
        throw diverged(i, e);
      }
    }
    return summary();
  }

 private:
  fs::path checkpoints() const { return dir_.path() / "checkpoints"; }

  /// The episode's row (the header first, when this is the table's first row).
  std::string row(int i, const EpisodeRecord& rec, const LearnerStats& stats) {
    std::string out;
    if (i == 0 || (header_.empty() && i == first_)) {
      header_ = episodeCsvHeader();
      for (const auto& [k, v] : stats) header_ += "," + k;
      if (first_ == 0) out = header_ + "\n";
    }
    out += episodeCsvRow(rec);
    char buf[64];
    for (const auto& [k, v] : stats) {
      std::snprintf(buf, sizeof buf, ",%.6g", v);
      out += buf;
    }
    return out;
  }

  void afterEpisode(int i, const EpisodeRecord& rec) {
    recent_success_.push_back(rec.success);
    if (recent_success_.size() > 100) recent_success_.erase(recent_success_.begin());
    const bool last = i + 1 == o_.episodes;
    const bool pinned =
        std::find(o_.checkpoint_at.begin(), o_.checkpoint_at.end(), i + 1) != o_.checkpoint_at.end();
    if ((i + 1) % o_.checkpoint_every == 0 || last || pinned || stopRequested())
      writeCheckpoint(learner_, checkpoints(), i + 1, agent_name_, features_, o_.keep_checkpoints,
                      o_.checkpoint_at);
    if (stopRequested() && !last)
      throw Interrupted("training stopped by a signal after episode " + std::to_string(i + 1) + " of " +
                        std::to_string(o_.episodes) + "; checkpoint " +
                        (checkpoints() / checkpointName(i + 1)).string() +
                        " is in place, --resume continues");
    report(i, rec);
  }

  /// A diverged learner (non-finite loss or parameters): stop; the checkpoints written so far stay.
  std::runtime_error diverged(int i, const std::exception& e) const {
    const std::string latest = readTextFile((checkpoints() / "latest").string());
    return std::runtime_error("training stopped in episode " + std::to_string(i) + ": " + e.what() +
                              "; the latest good checkpoint is " +
                              (latest.empty() ? std::string("none") : (checkpoints() / latest).string()));
  }

  double recentSuccessRate() const {
    double sr = 0;
    for (int v : recent_success_) sr += v;
    return recent_success_.empty() ? 0.0 : sr / static_cast<double>(recent_success_.size());
  }

  void report(int i, const EpisodeRecord& rec) {
    const auto now = std::chrono::steady_clock::now();
    if (!o_.progress || (now - last_report_ <= std::chrono::seconds(2) && i + 1 != o_.episodes)) return;
    last_report_ = now;
    const double elapsed = std::max(1e-9, std::chrono::duration<double>(now - start_).count());
    const double eps_per_s = (i + 1 - first_) / elapsed;
    spdlog::info(
        "episode {}/{}  return {:.1f}  success(last 100) {:.0f}%  {:.0f} env steps/s  {:.1f} updates/s  "
        "ETA {:.0f} s",
        i + 1, o_.episodes, rec.ret, 100 * recentSuccessRate(), steps_ / elapsed, updates_ / elapsed,
        (o_.episodes - i - 1) / eps_per_s);
  }

  TrainSummary summary() const {
    TrainSummary s;
    s.episodes = o_.episodes;
    s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    s.env_steps_per_second = steps_ / std::max(1e-9, s.wall_time_s);
    s.updates_per_second = updates_ / std::max(1e-9, s.wall_time_s);
    s.success_rate_last100 = recentSuccessRate();
    return s;
  }

  const TrainOptions& o_;
  const RunDirectory& dir_;
  const std::string& agent_name_;
  const std::vector<std::string> features_;  // the observation's, recorded in every checkpoint
  Learner& learner_;
  SupervisedAgent* shield_;
  std::chrono::steady_clock::time_point start_, last_report_;
  int first_ = 0;
  std::string header_;
  std::vector<int> recent_success_;
  long steps_ = 0, updates_ = 0;
};

}  // namespace

namespace {
/// A resumed run that already holds `episodes` is left as it is (config.yaml's revision and
/// summary.json's rates are the training's, not those of a process that trained nothing): its summary,
/// or nullopt when it must still train or has no summary.json (killed before writing it).
std::optional<TrainSummary> finishedRun(const RunDirectory& dir, int done, int episodes) {
  if (!dir.resuming() || done < episodes) return std::nullopt;
  const auto summary = readTrainSummary(dir.path());
  if (!summary || summary->episodes != done) return std::nullopt;
  spdlog::info("{} holds {} episodes (--episodes {}): nothing to train", dir.path().string(), done, episodes);
  return summary;
}
}  // namespace

std::optional<TrainSummary> readTrainSummary(const std::filesystem::path& run_dir) {
  const auto j = nlohmann::json::parse(readTextFile((run_dir / "summary.json").string()), nullptr, false);
  if (!j.is_object()) return std::nullopt;
  return TrainSummary{j.value("episodes", 0), j.value("success_rate_last100", 0.0),
                      j.value("env_steps_per_second", 0.0), j.value("updates_per_second", 0.0),
                      j.value("wall_time_s", 0.0)};
}

TrainSummary trainJob(const TrainOptions& o, const PluginRegistry& registry) {
  RunOptions as_run;
  as_run.scene_file = o.scene_file;
  as_run.overrides = o.overrides;
  as_run.agent = o.agent;
  as_run.supervisor = o.supervisor;
  const SceneConfig scene = jobScene(as_run);
  if (o.episodes < 1) throw ConfigError("--episodes must be at least 1");
  if (o.checkpoint_every < 1) throw ConfigError("--checkpoint-every must be at least 1");
  if (o.keep_checkpoints < 1) throw ConfigError("--keep-checkpoints must be at least 1");
  for (int at : o.checkpoint_at)
    if (at < 1 || at > o.episodes)
      throw ConfigError("--checkpoint-at " + std::to_string(at) + ": must be in [1, --episodes]");
  auto assets = SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
  std::unique_ptr<Learner> owned_learner = makeJobLearner(registry, scene.agent, assets);
  Learner* learner = owned_learner.get();
  // What acts: the learner, or the supervisor over it when the scene turns the supervisor on.
  const std::unique_ptr<SupervisedAgent> shield =
      scene.supervisor.enabled
          ? supervise(std::make_unique<LearnerAgent>(std::move(owned_learner)), registry, assets)
          : nullptr;

  YAML::Node config(YAML::NodeType::Map);
  config["scene"] = writeConfig(scene);
  config["train"]["agent"] = scene.agent.name;
  config["train"]["seed"] = o.seed;
  const std::string identity = emitYaml(config);
  config["train"]["episodes"] = o.episodes;
  config["train"]["git_revision"] = gitRevision();
  config["train"]["openblas_kernels"] = blasKernels();
  config["train"]["dnnl_kernels"] = dnnlKernels();

  const RunDirectory dir(o.out_dir, {.kind = "train", .identity = identity, .resume = o.resume});
  TrainStart start;
  makeRealDirectory(dir.path() / "checkpoints");
  if (dir.resuming()) start = resumeTraining(dir, *learner);
  if (const auto finished = finishedRun(dir, start.done, o.episodes)) return *finished;
  dir.writeConfig(emitYaml(config));

  TrackingEnv env(assets);
  const TrainSummary summary =
      TrainLoop(o, dir, scene.agent.name, env.layout().names(), *learner, shield.get())
          .run(env, std::move(start));
  nlohmann::json j = {{"episodes", summary.episodes},
                      {"agent", scene.agent.name},
                      {"success_rate_last100", summary.success_rate_last100},
                      {"env_steps_per_second", summary.env_steps_per_second},
                      {"updates_per_second", summary.updates_per_second},
                      {"wall_time_s", summary.wall_time_s},
                      {"git_revision", gitRevision()}};
  dir.write("summary.json", j.dump(2) + "\n");
  return summary;
}

}  // namespace auvlab
