// Collision regression: golden files under tests/regression/golden/ hold, for every shipped scene,
// hull poses with the clearance, nearest object and collision flag FCL gives, and a fixed-seed greedy
// episode's record. Any change to geometry, tiling, collision queries or dynamics shows up here.
//
// Regenerate (after a deliberate change, reviewed in the diff):
//   AUVLAB_UPDATE_GOLDEN=1 build/tests/test_regression
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "auvlab/agents/agent.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
const std::vector<std::string> kScenes = {"default",      "tracking_9d",    "tracking_18d", "tracking_27d",
                                          "tracking_36d", "tracking_dense", "small_open"};

bool updating() {
  return std::getenv("AUVLAB_UPDATE_GOLDEN") != nullptr;
}
std::string goldenPath(const std::string& name) {
  return sourcePath("tests/regression/golden/" + name);
}

/// The poses and their query results, one CSV line each.
std::string clearanceTable(const std::string& scene_name) {
  const SceneConfig scene = loadScene(sourcePath("scenes/" + scene_name + ".yaml"));
  auto assets = SceneAssets::build(scene);
  auto world = assets->makeCollisionWorld();
  Rng rng(Rng::derive(2026, scene_name));
  std::ostringstream out;
  out << "x,y,z,yaw,pitch,collision,clearance_m,seabed_m,nearest_obstacle\n";
  const Vec3 lo = scene.workspace.min, hi = scene.workspace.max;
  char buf[256];
  for (int i = 0; i < 60; ++i) {
    const Vec3 p(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
    const double yaw = rng.uniform(-kPi, kPi), pitch = rng.uniform(-0.6, 0.6);
    const Iso3 X_WS = makePose(p, rotationFromYawPitch(yaw, pitch)) * assets->X_BS();
    const bool hit = world->inCollision(SceneAssets::kHullQuery, X_WS);
    const Surroundings s = world->surroundings(SceneAssets::kHullQuery, X_WS, scene.sensing.range_m, 1);
    const std::string nearest = s.obstacles.empty() ? "-" : world->objectName(s.obstacles[0].object);
    std::snprintf(buf, sizeof buf, "%.3f,%.3f,%.3f,%.4f,%.4f,%d,%.4f,%.4f,%s\n", p.x(), p.y(), p.z(), yaw,
                  pitch, hit, hit ? 0.0 : std::min(s.clearance(), scene.sensing.range_m),
                  s.seabed.found() ? s.seabed.distance : -1.0, nearest.c_str());
    out << buf;
  }
  return out.str();
}

std::string greedyEpisodes(const std::string& scene_name) {
  auto assets = SceneAssets::build(loadScene(sourcePath("scenes/" + scene_name + ".yaml")));
  TrackingEnv env(assets);
  GreedyAgent greedy;
  std::ostringstream out;
  for (int i = 0; i < 3; ++i) out << episodeCsvRow(runEpisode(env, greedy, 11, i)) << "\n";
  return out.str();
}

/// Compares text with a golden file cell by cell, numbers within a tolerance that absorbs printing
/// noise only (1e-3 in the last printed digit's units is far below any geometric change).
void expectMatchesGolden(const std::string& name, const std::string& text) {
  const std::string path = goldenPath(name);
  if (updating()) {
    std::ofstream(path) << text;
    GTEST_SKIP() << "golden file rewritten: " << path;
  }
  const std::string golden = readFile(path);
  ASSERT_FALSE(golden.empty()) << "missing golden file " << path << "; run with AUVLAB_UPDATE_GOLDEN=1";
  std::istringstream a(text), b(golden);
  std::string la, lb;
  int line = 0;
  while (std::getline(b, lb)) {
    ++line;
    ASSERT_TRUE(std::getline(a, la)) << name << ": fewer lines than the golden file";
    std::istringstream ca(la), cb(lb);
    std::string fa, fb;
    while (std::getline(cb, fb, ',')) {
      ASSERT_TRUE(std::getline(ca, fa, ',')) << name << ":" << line;
      char* end_a = nullptr;
      char* end_b = nullptr;
      const double va = std::strtod(fa.c_str(), &end_a), vb = std::strtod(fb.c_str(), &end_b);
      if (*end_b == '\0' && !fb.empty() && *end_a == '\0')
        EXPECT_NEAR(va, vb, 2e-4 * std::max(1.0, std::abs(vb))) << name << ":" << line << " `" << lb << "`";
      else
        EXPECT_EQ(fa, fb) << name << ":" << line;
    }
  }
  EXPECT_FALSE(std::getline(a, la)) << name << ": more lines than the golden file";
}
}  // namespace

class SceneRegression : public testing::TestWithParam<std::string> {};

TEST_P(SceneRegression, ClearanceAtFixedPoses) {
  expectMatchesGolden(GetParam() + "_clearance.csv", clearanceTable(GetParam()));
}

TEST_P(SceneRegression, GreedyEpisodesWithFixedSeed) {
  expectMatchesGolden(GetParam() + "_greedy.csv", greedyEpisodes(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(ShippedScenes, SceneRegression, testing::ValuesIn(kScenes));
