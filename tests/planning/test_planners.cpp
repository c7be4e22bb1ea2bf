// OMPL planner plugins: every state and motion segment of every solution keeps the clearance margin
// by an independent FCL query, and success rates over seeded runs on the shipped scenes (OMPL style).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include <nlohmann/json.hpp>

#include "auvlab/common/rng.h"
#include "auvlab/plugin_api/planner.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/scene/scene_loader.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
struct Case {
  std::string planner;
  std::string scene;
  double budget_s;  // time to the first solution allowed per run
};

std::shared_ptr<const SceneAssets> assets(const std::string& scene) {
  static std::map<std::string, std::shared_ptr<const SceneAssets>> cache;
  auto& a = cache[scene];
  if (!a) a = SceneAssets::build(loadScene(sourcePath("scenes/" + scene + ".yaml")));
  return a;
}

/// Free start and goal pairs far apart, drawn once per scene from a fixed seed.
std::vector<std::pair<Vec3, Vec3>> queries(const SceneAssets& a, int n, double radius) {
  auto world = a.makeCollisionWorld();
  const int q = world->addQuery(CollisionShape::sphere(radius + 0.5));
  world->update();
  const WorkspaceConfig& ws = a.scene().workspace;
  Rng rng(99);
  auto sample = [&] {
    for (;;) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = rng.uniform(ws.min[k] + 3, ws.max[k] - 3);
      if (!world->inCollision(q, Iso3(Eigen::Translation3d(p))) && !world->underSeabed(p, ws.max.z()))
        return p;
    }
  };
  std::vector<std::pair<Vec3, Vec3>> out;
  while (static_cast<int>(out.size()) < n) {
    const Vec3 s = sample(), g = sample();
    if ((s - g).norm() > 0.5 * (ws.max - ws.min).head<2>().norm()) out.emplace_back(s, g);
  }
  return out;
}
}  // namespace

class PlannerSuite : public testing::TestWithParam<Case> {};

TEST_P(PlannerSuite, SolutionsKeepTheMarginAndSucceedAtLeast95PercentOf50Runs) {
  const Case& c = GetParam();
  auto a = assets(c.scene);
  PluginRegistry registry;
  const double margin = 1.0;
  auto planner = registry.makePlanner(c.planner, {{"margin_m", "1.0", {}}}, a);
  const double half_length = 0.5 * a->scene().auv.shape.length_m;
  // The independent check: a fresh FCL world and a sphere of the hull's half-length.
  auto world = makeFclCollisionWorld();
  if (a->seabed())
    world->addObject(CollisionShape::triangles(a->seabed()), Iso3::Identity(), ObjectKind::Seabed, "seabed",
                     false);
  for (const auto& o : a->obstacles()) world->addObject(o.shape, o.X_WO, ObjectKind::Obstacle, o.name, false);
  const int hull = world->addQuery(CollisionShape::sphere(half_length));
  world->update();

  const auto pairs = queries(*a, 50, planner->clearanceRadius());
  int solved = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    PlanningRequest r;
    r.start_W = pairs[i].first;
    r.goal_W = pairs[i].second;
    r.time_budget_s = c.budget_s;
    r.seed = i + 1;
    r.stop_at_first_solution = true;
    const PlanResult result = planner->plan(r);
    if (!result.solved) continue;
    ++solved;
    EXPECT_NEAR(result.path_W.front().x(), r.start_W.x(), 1e-9);
    EXPECT_NEAR(result.path_W.back().x(), r.goal_W.x(), 1e-9);
    // Every state and every segment, sampled at a quarter of the margin.
    const double clearance = pathClearance(*world, hull, result.path_W, margin / 4);
    EXPECT_GE(clearance, margin - margin / 4 - 1e-6) << c.planner << " run " << i;
    EXPECT_NEAR(result.length_m, pathLength(result.path_W), 1e-9);
    EXPECT_GT(result.validity_checks, 0);
  }
  EXPECT_GE(solved, 48) << c.planner << " on " << c.scene << ": " << solved << "/50 solved within "
                        << c.budget_s << " s";
}

INSTANTIATE_TEST_SUITE_P(
    ShippedScenes, PlannerSuite,
    testing::Values(Case{"rrtconnect", "default", 0.5}, Case{"rrtconnect", "tracking_9d", 0.5},
                    Case{"rrtstar", "tracking_9d", 1.5}, Case{"informed_rrtstar", "default", 1.5},
                    Case{"bitstar", "default", 0.5}, Case{"prmstar", "tracking_9d", 0.5}),
    [](const testing::TestParamInfo<Case>& param_info) {
      return param_info.param.planner + "_" + param_info.param.scene;
    });

TEST(Planner, OptimizingPlannersImproveWithTime) {
  // Within one run, every solution an optimizing planner reports costs no more than the one before,
  // and given time it finds several.
  auto a = assets("default");
  PluginRegistry registry;
  for (const char* name : {"rrtstar", "informed_rrtstar"}) {
    auto planner = registry.makePlanner(name, {}, a);
    PlanningRequest r;
    r.start_W = Vec3(-110, -110, -22);
    r.goal_W = Vec3(100, 90, -20);
    r.time_budget_s = 2.0;
    const PlanResult result = planner->plan(r);
    ASSERT_TRUE(result.solved) << name;
    ASSERT_GE(result.solution_costs.size(), 2u) << name;
    for (std::size_t i = 1; i < result.solution_costs.size(); ++i)
      EXPECT_LE(result.solution_costs[i], result.solution_costs[i - 1] + 1e-9) << name;
    EXPECT_LT(result.solution_costs.back(), result.solution_costs.front()) << name;
    EXPECT_GE(result.length_m, (r.goal_W - r.start_W).norm() - 1e-6);  // never shorter than the straight line
  }
}

TEST(Planner, AnIterationBudgetRepeatsASeededPlanExactlyUnderLoad) {
  // A time budget ends where the clock says, so a loaded machine plans less; an iteration budget ends
  // after the same work, so `auvlab plan --iterations` (a fresh process each time: OMPL's own
  // generators are process-wide) gives the same path and the same count of validity checks with two
  // threads competing for the cores.
  const auto dir = tempDir("plan-iterations");
  auto plan = [&](const std::string& planner, int iterations, const std::string& out) {
    const std::string cmd = binaryPath("bin/auvlab") + " plan " + sourcePath("scenes/default.yaml") +
                            " --planner " + planner + " --start=-110,-110,-22 --goal=100,90,-20 --seed 7" +
                            " --time 0.000001 --iterations " + std::to_string(iterations) + " --out " +
                            (dir / out).string() + " > /dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const nlohmann::json stats = nlohmann::json::parse(readFile((dir / out / "stats.json").string()));
    return std::make_pair(readFile((dir / out / "path.csv").string()), stats["validity_checks"].get<long>());
  };
  // Iterations enough for a solution around the obstacles (BIT* counts batches of samples). Not PRM*:
  // OMPL's PRM checks for a solution on a second thread while it grows the roadmap, so how far the
  // roadmap grows between checks is the scheduler's (docs/plugins.md says so).
  const std::vector<std::pair<std::string, int>> planners = {
      {"rrtconnect", 200}, {"rrtstar", 200}, {"informed_rrtstar", 200}, {"bitstar", 3000}};
  for (const auto& [name, iterations] : planners) {
    const auto quiet = plan(name, iterations, name + "-quiet");
    std::atomic<bool> stop{false};
    std::vector<std::thread> load;
    load.reserve(2);
    for (int t = 0; t < 2; ++t)
      load.emplace_back([&stop] {
        volatile double x = 0;
        while (!stop) x = x + 1;
      });
    const auto loaded = plan(name, iterations, name + "-loaded");
    stop = true;
    for (auto& t : load) t.join();
    EXPECT_GT(std::count(quiet.first.begin(), quiet.first.end(), '\n'), 3)
        << name << ": a path around obstacles";
    EXPECT_EQ(quiet.first, loaded.first) << name;
    EXPECT_EQ(quiet.second, loaded.second) << name;
  }
}

TEST(PlannerBenchmark, WritesALogThatOmplsOwnStatisticsToolReads) {
  const auto dir = tempDir("bench-planners");
  const std::string log = (dir / "planners.log").string(), db = (dir / "planners.db").string();
  const std::string cmd = binaryPath("bin/auvlab") + " bench-planners " +
                          sourcePath("scenes/tracking_9d.yaml") +
                          " --planners rrtconnect,bitstar --runs 3 --time 0.2 --out " + log + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string text = readFile(log);
  EXPECT_NE(text.find("3 runs per planner"), std::string::npos);
  EXPECT_NE(text.find("geometric_rrtconnect"), std::string::npos);
  // OMPL's ompl_benchmark_statistics (package ompl-demos) turns the log into its SQLite database.
  ASSERT_EQ(std::system(("ompl_benchmark_statistics " + log + " -d " + db + " > /dev/null").c_str()), 0);
  const std::string count = dir / "count.txt";
  ASSERT_EQ(std::system(("python3 -c \"import sqlite3; c = sqlite3.connect('" + db +
                         "'); print(c.execute('select count(*) from runs').fetchone()[0])\" > " + count)
                            .c_str()),
            0);
  EXPECT_EQ(std::stoi(readFile(count)), 6);
}
