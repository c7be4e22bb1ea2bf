#pragma once
// The `auvlab train` job: episodes of a Learner with updates, a progress line, per-episode rows in
// DIR/episodes.csv (the episode record plus the learner's statistics), and checkpoints in
// DIR/checkpoints/ckpt-NNNNNN written to a temporary folder and renamed, with DIR/checkpoints/latest
// naming the newest (written atomically), so a crash never leaves a broken latest checkpoint.
// --resume continues from the latest checkpoint until the run holds --episodes episodes.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "auvlab/env/tracking_env.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/registry.h"

namespace auvlab {

class SupervisedAgent;

struct TrainOptions {
  std::string scene_file;
  std::vector<std::string> overrides;
  std::string agent;
  std::string supervisor;  // a planner alias: train through the shield (the supervisor wraps the learner)
  int episodes = 100;
  std::uint64_t seed = 1;
  std::string out_dir;
  int checkpoint_every = 10;       // episodes
  int keep_checkpoints = 2;        // the newest N are kept (the final one is the newest); older ones removed
  std::vector<int> checkpoint_at;  // also checkpoint after these episodes, and keep those (stage evaluations)
  bool resume = false;
  bool progress = true;
};

struct TrainSummary {
  int episodes = 0;
  double success_rate_last100 = 0, env_steps_per_second = 0, updates_per_second = 0, wall_time_s = 0;
};

/// DIR/summary.json of a training run directory, written when `auvlab train` reaches its --episodes:
/// nullopt when there is none, or it is unreadable (a run killed before writing it is not finished).
/// One reader for the trainer's resume and the experiment runner's "already trained" check.
std::optional<TrainSummary> readTrainSummary(const std::filesystem::path& run_dir);

/// One step of training, as `auvlab train` runs it: the learner acts, the environment steps, the
/// learner observes the transition and updates. `scratch` holds the observation before the step (kept
/// by the caller to reuse its storage). Returns the number of gradient updates done.
int trainingStep(TrackingEnv& env, Learner& learner, std::vector<double>& scratch);
/// The same through the shield: `shield` (the supervisor wrapping `learner`; null for none) chooses the
/// executed action; the learner observes the executed action, flagged when the supervisor replaced its
/// own, so that it learns from what happened (shielded RL). The supervisor's hold is recorded as its
/// equal, accelerate by 0; the learner's own actions exactly as chosen.
int trainingStep(TrackingEnv& env, Learner& learner, SupervisedAgent* shield, std::vector<double>& scratch);

TrainSummary trainJob(const TrainOptions& options, const PluginRegistry& registry);

}  // namespace auvlab
