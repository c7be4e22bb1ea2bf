#pragma once
// Benchmarks planners on one query and writes OMPL's benchmark log format, so OMPL's own
// ompl_benchmark_statistics (and Planner Arena) read it. Works for any Planner, OMPL or not.

#include <string>
#include <vector>

#include "auvlab/plugin_api/planner.h"

namespace auvlab {

class PluginRegistry;

struct PlannerBenchmarkOptions {
  std::vector<std::string> planners;
  int runs = 10;
  double time_s = 1.0;
  Vec3 start_W = Vec3::Zero();
  Vec3 goal_W = Vec3::Zero();
  std::uint64_t seed = 1;
  bool stop_at_first_solution = false;
  std::string experiment = "auvlab";
};

/// Runs every planner `runs` times (seeds seed, seed+1, ...) and writes the log to `file`.
/// Returns the results per planner, in the order given.
std::vector<std::vector<PlanResult>> benchmarkPlanners(const PluginRegistry& registry,
                                                       const std::shared_ptr<const SceneAssets>& assets,
                                                       const PlannerBenchmarkOptions& options,
                                                       const std::string& file);

/// The query `auvlab bench-planners` uses by default: from the AUV's start to the far corner of the
/// target spawn box, at the box's middle depth (world frame, m).
Vec3 defaultBenchmarkStart(const SceneConfig& scene);
Vec3 defaultBenchmarkGoal(const SceneConfig& scene);

/// `auvlab bench-planners`: checks that every planner exists, builds the scene's assets, benchmarks
/// (benchmarkPlanners, the scene's name as the experiment) and returns the summary it prints: solved
/// runs and mean time per planner, and how to read the log.
std::string benchmarkPlannersOnScene(const SceneConfig& scene, const PluginRegistry& registry,
                                     PlannerBenchmarkOptions options, const std::string& file);

}  // namespace auvlab
