#pragma once
// Runs episodes of an agent in a TrackingEnv and writes the run directory:
//   DIR/config.yaml      resolved scene, run options, seed, git revision
//   DIR/episodes.csv     one row per episode (deterministic: byte-identical for the same seed)
//   DIR/summary.json     rates, means and wall-clock throughput
//   DIR/trajectories/    one CSV per episode, one row per step
// Episode i is seeded with Rng::derive(seed, "episode/i"), so episodes are independent of each other,
// and an interrupted run resumes at the first missing episode with identical results.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "auvlab/agents/agent.h"
#include "auvlab/env/tracking_env.h"
#include "auvlab/plugin_api/registry.h"

namespace auvlab {

struct RunOptions {
  std::string scene_file;
  std::vector<std::string> overrides;
  std::string agent;       // empty: the scene's agent.name
  std::string supervisor;  // non-empty: turn the supervisor on with this planner
  int episodes = 10;
  std::uint64_t seed = 1;
  std::string out_dir;
  bool trajectories = true;
  bool resume = false;     // continue a run directory that holds fewer episodes
  bool overwrite = false;  // replace a run directory's results
  bool progress = true;
  std::string checkpoint;  // a learner checkpoint to evaluate greedily (epsilon 0, no noise)
  int first_episode = 0;   // run episodes [first_episode, episodes): one episode replayed alone
};

/// The columns every episodes.csv starts with.
const std::vector<std::string>& episodeCsvColumns();
/// Those columns as the header line (without its newline).
std::string episodeCsvHeader();
std::string episodeCsvRow(const EpisodeRecord& r);
/// A row back from its columns (later columns, as training runs add, are ignored); a malformed row is a
/// ConfigError at FILE:LINE.
EpisodeRecord parseEpisodeCsvRow(const std::string& line, const std::string& file, int line_no);

/// Seed of episode `index` of a run seeded with `seed`.
std::uint64_t episodeSeed(std::uint64_t seed, int index);

/// What a job does around every step of an episode (either may be empty): a run writes the trajectory
/// after each step, training keeps the observation before it and learns from the step after it.
struct StepHooks {
  std::function<void(const TrackingEnv&)> before;  // the state the agent is about to act in
  std::function<void(const HybridAction&, const StepResult&)> after;
};

/// Runs episode `index` of a run seeded with `seed`, the one episode loop of every job: reset, the
/// agent's beginEpisode, act and step until done (with `hooks`), the record with the agent's fields.
EpisodeRecord runEpisode(TrackingEnv& env, Agent& agent, std::uint64_t seed, int index,
                         const StepHooks& hooks = {});

/// Summary statistics over records, as written to summary.json.
struct RunSummary {
  int episodes = 0;
  double success_rate = 0, collision_rate = 0, out_of_bounds_rate = 0, mean_return = 0,
         mean_path_length_m = 0, mean_steps = 0, mean_targets_captured = 0, mean_min_clearance_m = 0,
         intervention_rate = 0;
  double env_steps_per_second = 0, wall_time_s = 0;
};
RunSummary summarize(const std::vector<EpisodeRecord>& records);

/// The `auvlab run` job. Throws ConfigError for bad input (exit 2).
RunSummary runJob(const RunOptions& options, const PluginRegistry& registry);

/// The scene of a job with the command line's agent and supervisor choices applied.
SceneConfig jobScene(const RunOptions& options);

}  // namespace auvlab
