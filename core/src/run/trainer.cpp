#include "auvlab/run/trainer.h"

#include "auvlab/agents/supervisor.h"

#include "auvlab/common/file_io.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/run/job_agent.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvlab/common/compute.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/learning/learner.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/run_lock.h"
#include "auvlab/scene/scene_loader.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
std::string checkpointName(int episodes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "ckpt-%06d", episodes);
  return buf;
}

/// Removes all but the newest `keep` checkpoints (by name: ckpt-NNNNNN sorts by episode). Called after
/// `latest` names the new one, so a stop at any moment leaves the latest checkpoint in place.
void pruneCheckpoints(const fs::path& ckpt_dir, int keep) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(ckpt_dir)) {
    const std::string n = entry.path().filename().string();
    if (entry.is_directory() && n.rfind("ckpt-", 0) == 0 && n.find(".tmp") == std::string::npos)
      names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  for (std::size_t k = 0; k + static_cast<std::size_t>(keep) < names.size(); ++k)
    fs::remove_all(ckpt_dir / names[k]);
}

/// Writes DIR/checkpoints/ckpt-<episodes> (in a temporary folder, synced, renamed) and names it latest.
void writeCheckpoint(const Learner& learner, const fs::path& ckpt_dir, int episodes,
                     const std::string& agent_name, int keep) {
  const std::string name = checkpointName(episodes);
  const fs::path tmp = ckpt_dir / (name + ".tmp");
  fs::remove_all(tmp);
  learner.save((tmp / "learner").string());
  sealCheckpoint(tmp, episodes, agent_name);  // manifest.json with every file's checksum
  syncTree(tmp);                              // on disk before it is renamed into place and named by `latest`
  fs::remove_all(ckpt_dir / name);
  fs::rename(tmp, ckpt_dir / name);
  syncDirectory(ckpt_dir);
  writeFileAtomic((ckpt_dir / "latest").string(), name);
  pruneCheckpoints(ckpt_dir, keep);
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

int trainingStep(TrackingEnv& env, Learner& learner, std::vector<double>& scratch) {
  return trainingStep(env, learner, nullptr, scratch);
}

int trainingStep(TrackingEnv& env, Learner& learner, SupervisedAgent* shield, std::vector<double>& scratch) {
  Agent& actor = shield ? static_cast<Agent&>(*shield) : learner;
  scratch = env.observation();
  const HybridAction a = actor.act(env);
  const StepResult r = env.step(a);
  Transition t;
  t.observation = &scratch;
  t.action = a;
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

// NOLINTNEXTLINE(readability-function-size): issue 14's RunDirectory type is to split it (and runJob)
TrainSummary trainJob(const TrainOptions& o, const PluginRegistry& registry) {
  RunOptions as_run;
  as_run.scene_file = o.scene_file;
  as_run.overrides = o.overrides;
  as_run.agent = o.agent;
  as_run.supervisor = o.supervisor;
  const SceneConfig scene = jobScene(as_run);
  if (o.episodes < 1) throw ConfigError("--episodes must be at least 1");
  auto assets = SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
  std::unique_ptr<Learner> owned_learner = registry.makeLearner(scene.agent, assets);
  Learner* learner = owned_learner.get();
  // What acts: the learner, or the supervisor over it when the scene turns the supervisor on.
  const std::unique_ptr<SupervisedAgent> shield =
      scene.supervisor.enabled ? supervise(std::move(owned_learner), registry, assets) : nullptr;
  Agent& actor = shield ? static_cast<Agent&>(*shield) : *learner;

  const fs::path dir(o.out_dir), ckpt_dir = dir / "checkpoints", csv = dir / "episodes.csv";
  const RunDirectoryLock lock(dir);  // held until the job returns
  YAML::Node config(YAML::NodeType::Map);
  config["scene"] = writeConfig(scene);
  config["train"]["agent"] = scene.agent.name;
  config["train"]["seed"] = o.seed;
  const std::string identity = emitYaml(config);
  config["train"]["episodes"] = o.episodes;
  config["train"]["git_revision"] = gitRevision();
  config["train"]["openblas_kernels"] = blasKernels();
  config["train"]["dnnl_kernels"] = dnnlKernels();

  int done = 0;
  std::string header;
  std::vector<int> recent_success;
  if (fs::exists(csv)) {
    if (!o.resume)
      throw ConfigError(SourceLocation{csv.string(), 0, 0},
                        "the run directory already holds a training run; pass --resume");
    if (readTextFile((dir / ".train-identity.yaml").string()) != identity)
      throw ConfigError(SourceLocation{(dir / "config.yaml").string(), 0, 0},
                        "--resume: scene, agent or seed differ from the run being resumed");
    const std::string latest = readTextFile((ckpt_dir / "latest").string());
    if (!latest.empty()) {
      done = verifyCheckpoint(ckpt_dir / latest);  // before any learner state changes
      learner->load((ckpt_dir / latest / "learner").string());
    }
    // Keep the header and the rows the checkpoint covers; later rows are rerun identically. Before the
    // first checkpoint nothing is kept: episode 0 writes the header again (a kill may have cut it).
    std::stringstream ss(readTextFile(csv.string()));
    std::string line, kept;
    if (done > 0) {
      std::getline(ss, header);
      kept = header + "\n";
      for (int i = 0; i < done && std::getline(ss, line); ++i) kept += line + "\n";
    }
    writeFileAtomic(csv.string(), kept);
    recent_success = recentSuccess(kept, csv.string());
    spdlog::info("resuming {} from checkpoint {} ({} episodes done)", dir.string(),
                 latest.empty() ? "-" : latest, done);
  } else {
    fs::create_directories(ckpt_dir);
  }
  writeFileAtomic((dir / "config.yaml").string(), emitYaml(config));
  writeFileAtomic((dir / ".train-identity.yaml").string(), identity);

  TrackingEnv env(assets);
  learner->setTraining(true);
  std::ofstream rows(csv, std::ios::app);
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  long steps = 0, updates = 0;
  std::vector<double> obs_before;
  for (int i = done; i < o.episodes; ++i) {
    try {
      const std::uint64_t s = episodeSeed(o.seed, i);
      env.reset(s);
      actor.beginEpisode(env, s);
      while (!env.done()) {
        updates += trainingStep(env, *learner, shield.get(), obs_before);
        ++steps;
      }
      EpisodeRecord rec = env.record();
      rec.episode = i;
      actor.fillRecord(rec);  // the shield's interventions too
      const LearnerStats stats = learner->episodeStats();
      actor.endEpisode(rec);
      if (i == 0 || (header.empty() && i == done)) {
        header = "";
        for (const auto& c : episodeCsvColumns()) header += (header.empty() ? "" : ",") + c;
        for (const auto& [k, v] : stats) header += "," + k;
        if (done == 0) rows << header << "\n";
      }
      std::string row = episodeCsvRow(rec);
      char buf[64];
      for (const auto& [k, v] : stats) {
        std::snprintf(buf, sizeof buf, ",%.6g", v);
        row += buf;
      }
      rows << row << "\n";
      rows.flush();
      recent_success.push_back(rec.success);
      if (recent_success.size() > 100) recent_success.erase(recent_success.begin());
      const bool last = i + 1 == o.episodes;
      if ((i + 1) % o.checkpoint_every == 0 || last || stopRequested())
        writeCheckpoint(*learner, ckpt_dir, i + 1, scene.agent.name, o.keep_checkpoints);
      if (stopRequested() && !last)
        throw Interrupted("training stopped by a signal after episode " + std::to_string(i + 1) + " of " +
                          std::to_string(o.episodes) + "; checkpoint " +
                          (ckpt_dir / checkpointName(i + 1)).string() + " is in place, --resume continues");
      const auto now = std::chrono::steady_clock::now();
      if (o.progress && (now - last_report > std::chrono::seconds(2) || i + 1 == o.episodes)) {
        last_report = now;
        const double elapsed = std::chrono::duration<double>(now - start).count();
        double sr = 0;
        for (int v : recent_success) sr += v;
        sr /= static_cast<double>(recent_success.size());
        const double eps_per_s = (i + 1 - done) / std::max(1e-9, elapsed);
        spdlog::info(
            "episode {}/{}  return {:.1f}  success(last 100) {:.0f}%  {:.0f} env steps/s  {:.1f} updates/s  "
            "ETA {:.0f} s",
            i + 1, o.episodes, rec.ret, 100 * sr, steps / std::max(1e-9, elapsed),
            updates / std::max(1e-9, elapsed), (o.episodes - i - 1) / eps_per_s);
      }
    } catch (const ConfigError&) {
      throw;
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& e) {
      // A diverged learner (non-finite loss or parameters): stop; the checkpoints written so far stay.
      const std::string latest = readTextFile((ckpt_dir / "latest").string());
      throw std::runtime_error("training stopped in episode " + std::to_string(i) + ": " + e.what() +
                               "; the latest good checkpoint is " +
                               (latest.empty() ? std::string("none") : (ckpt_dir / latest).string()));
    }
  }
  TrainSummary summary;
  summary.episodes = o.episodes;
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.env_steps_per_second = steps / std::max(1e-9, summary.wall_time_s);
  summary.updates_per_second = updates / std::max(1e-9, summary.wall_time_s);
  for (int v : recent_success) summary.success_rate_last100 += v;
  if (!recent_success.empty()) summary.success_rate_last100 /= static_cast<double>(recent_success.size());
  nlohmann::json j = {{"episodes", summary.episodes},
                      {"agent", scene.agent.name},
                      {"success_rate_last100", summary.success_rate_last100},
                      {"env_steps_per_second", summary.env_steps_per_second},
                      {"updates_per_second", summary.updates_per_second},
                      {"wall_time_s", summary.wall_time_s},
                      {"git_revision", gitRevision()}};
  writeFileAtomic((dir / "summary.json").string(), j.dump(2) + "\n");
  return summary;
}

}  // namespace auvlab
