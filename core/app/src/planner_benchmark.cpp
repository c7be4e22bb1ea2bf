#include "auvlab/app/planner_benchmark.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <sstream>

#include "auvlab/common/file_io.h"
#include "auvlab/plugin_api/registry.h"

namespace auvlab {

std::vector<std::vector<PlanResult>> benchmarkPlanners(const PluginRegistry& registry,
                                                       const std::shared_ptr<const SceneAssets>& assets,
                                                       const PlannerBenchmarkOptions& o,
                                                       const std::string& file) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::time_t started = std::time(nullptr);
  std::vector<std::vector<PlanResult>> all;
  auto last_line = t0;
  for (std::size_t p = 0; p < o.planners.size(); ++p) {
    const std::string& name = o.planners[p];
    auto planner = registry.makePlanner(name, {}, assets);
    std::vector<PlanResult> results;
    int solved = 0;
    for (int i = 0; i < o.runs; ++i) {
      PlanningRequest r;
      r.start_W = o.start_W;
      r.goal_W = o.goal_W;
      r.time_budget_s = o.time_s;
      r.seed = o.seed + static_cast<std::uint64_t>(i);
      r.stop_at_first_solution = o.stop_at_first_solution;
      results.push_back(planner->plan(r));
      solved += results.back().solved;
      // Progress on stderr: a line per planner, and every 2 s within a long one.
      const auto now = std::chrono::steady_clock::now();
      if (i + 1 == o.runs || now - last_line > std::chrono::seconds(2)) {
        last_line = now;
        spdlog::info("bench-planners: planner {}/{} {}: run {}/{}, solved {}", p + 1, o.planners.size(), name,
                     i + 1, o.runs, solved);
      }
    }
    all.push_back(std::move(results));
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The layout of ompl::tools::Benchmark::saveResultsToStream (OMPL 1.5).
  std::ostringstream out;
  char host[256] = "UNKNOWN";
  gethostname(host, sizeof host - 1);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%b-%d %H:%M:%S", std::localtime(&started));
  out << "OMPL version 1.5.2\n";
  out << "Experiment " << o.experiment << "\n";
  out << "3 experiment properties\n";
  out << "scene TEXT = " << assets->scene().name << "\n";  // "name TYPE = value"
  out << "start TEXT = " << o.start_W.x() << "," << o.start_W.y() << "," << o.start_W.z() << "\n";
  out << "goal TEXT = " << o.goal_W.x() << "," << o.goal_W.y() << "," << o.goal_W.z() << "\n";
  out << "Running on " << host << "\n";
  out << "Starting at " << date << "\n";
  out << "<<<|\nauvlab " << gitRevision() << ": 3-D position planning for the hull sphere\n|>>>\n";
  out << "<<<|\n|>>>\n";
  out << o.seed << " is the random seed\n";
  out << o.time_s << " seconds per run\n";
  out << "-1 MB per run\n";
  out << o.runs << " runs per planner\n";
  out << total << " seconds spent to collect the data\n";
  out << "0 enum types\n";
  out << o.planners.size() << " planners\n";
  const char* properties[] = {"time REAL",
                              "solved BOOLEAN",
                              "solution length REAL",
                              "solution clearance REAL",
                              "time to first solution REAL",
                              "valid state checks INTEGER"};
  for (std::size_t p = 0; p < o.planners.size(); ++p) {
    out << "geometric_" << o.planners[p] << "\n";
    out << "0 common properties\n";
    out << std::size(properties) << " properties for each run\n";
    for (const char* prop : properties) out << prop << "\n";
    out << all[p].size() << " runs\n";
    for (const auto& r : all[p]) {
      out << r.planning_time_s << "; " << (r.solved ? 1 : 0) << "; ";
      if (r.solved) out << r.length_m;
      out << "; ";
      if (r.solved) out << r.min_clearance_m;
      out << "; ";
      if (r.first_solution_time_s >= 0) out << r.first_solution_time_s;
      out << "; " << r.validity_checks << "; \n";
    }
    out << ".\n";
  }
  writeFileAtomic(file, out.str());
  return all;
}

Vec3 defaultBenchmarkStart(const SceneConfig& scene) {
  return scene.auv.start.position;
}

Vec3 defaultBenchmarkGoal(const SceneConfig& scene) {
  const TargetsConfig& t = scene.targets;
  return {t.spawn_max.x(), t.spawn_max.y(), 0.5 * (t.spawn_min.z() + t.spawn_max.z())};
}

std::string benchmarkPlannersOnScene(const SceneConfig& scene, const PluginRegistry& registry,
                                     PlannerBenchmarkOptions options, const std::string& file) {
  for (const auto& p : options.planners) registry.require(p, PluginKind::Planner);
  options.experiment = scene.name;
  const auto assets = SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
  const auto results = benchmarkPlanners(registry, assets, options, file);
  std::ostringstream out;
  for (std::size_t i = 0; i < results.size(); ++i) {
    int solved = 0;
    double time = 0;
    for (const auto& r : results[i]) {
      solved += r.solved;
      time += r.planning_time_s;
    }
    out << options.planners[i] << ": solved " << solved << "/" << results[i].size() << ", mean time "
        << time / static_cast<double>(results[i].size()) << " s\n";
  }
  out << "wrote " << file << " (read it with ompl_benchmark_statistics " << file << " -d FILE.db)\n";
  return out.str();
}

}  // namespace auvlab
