// The tracking environment: observation presets and bounds, each reward term, termination causes, and
// determinism.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <random>
#include <set>

#include "auvlab/agents/agent.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
std::shared_ptr<const SceneAssets> assetsFor(const std::string& scene,
                                             const std::vector<std::string>& overrides = {}) {
  return SceneAssets::build(loadScene(sourcePath("scenes/" + scene + ".yaml"), overrides));
}

/// R^2 of the least-squares fit y ~ [1, X].
double linearFitR2(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  Eigen::MatrixXd A(X.rows(), X.cols() + 1);
  A << Eigen::VectorXd::Ones(X.rows()), X;
  const Eigen::VectorXd beta = A.colPivHouseholderQr().solve(y);
  const double ss_res = (y - A * beta).squaredNorm();
  const double ss_tot = (y.array() - y.mean()).matrix().squaredNorm();
  return 1.0 - ss_res / ss_tot;
}

/// A small open-water scene (no seabed) written for one test, with one obstacle wall ahead.
std::string openScene(const std::filesystem::path& dir, const std::string& extra) {
  return writeFile(dir / "open.yaml", std::string(R"(workspace: {min: [-100, -100, -50], max: [100, 100, 0]}
auv: {start: {position: [0, 0, -25], yaw_deg: 0}}
targets: {count: 1, spawn_min: [60, -5, -26], spawn_max: [70, 5, -24], min_start_distance_m: 10,
          motion: {type: random_waypoint, speed_mps: 0.0}}
noise: {enabled: false}
current: {enabled: false}
)") + extra);
}
}  // namespace

TEST(Observation, PresetsHaveTheirSizesAndAllFourGroups) {
  for (int preset : {9, 18, 27, 36}) {
    const ObservationLayout layout = presetLayout(preset);
    EXPECT_EQ(layout.dim(), preset);
    int total = 0;
    for (int g = 0; g < kFeatureGroups; ++g) {
      EXPECT_GT(layout.size[g], 0) << "preset " << preset << " group " << g;
      EXPECT_EQ(layout.offset[g], total);
      for (int i = 0; i < layout.size[g]; ++i)
        EXPECT_EQ(static_cast<int>(featureInfo(layout.features[total + i]).group), g);
      total += layout.size[g];
    }
    const auto names = layout.names();
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << "duplicate feature";
  }
  EXPECT_THROW(presetLayout(10), std::invalid_argument);
}

TEST(Observation, EveryFeatureStaysInUnitIntervalAlongRandomAndGreedyRollouts) {
  for (const char* scene : {"tracking_9d", "tracking_18d", "tracking_27d", "tracking_36d"}) {
    TrackingEnv env(assetsFor(scene));
    ASSERT_EQ(env.layout().dim(), env.scene().observation.preset);
    RandomAgent random;
    GreedyAgent greedy;
    for (Agent* agent : std::initializer_list<Agent*>{&random, &greedy}) {
      for (int ep = 0; ep < 2; ++ep) {
        env.reset(100 + ep);
        agent->beginEpisode(env, 100 + ep);
        while (!env.done()) {
          for (double v : env.observation()) {
            ASSERT_GE(v, 0.0);
            ASSERT_LE(v, 1.0);
          }
          env.step(agent->act(env));
        }
      }
    }
  }
}

TEST(TrackingEnv, DistanceRewardIsApproachTowardTheNearestTarget) {
  const auto dir = tempDir("reward-d");
  TrackingEnv env(SceneAssets::build(loadScene(openScene(dir, ""))));
  env.reset(1);
  GreedyAgent greedy;
  for (int i = 0; i < 30 && !env.done(); ++i) {
    const int j = env.nearestTarget();
    const double before = (env.targets()[j].p_W - env.vehicle().p_W).norm();
    const StepResult r = env.step(greedy.act(env));
    const double after = (env.targets()[j].p_W - env.vehicle().p_W).norm();
    EXPECT_NEAR(r.reward.distance, env.scene().reward.alpha_d * (before - after), 1e-12);
    EXPECT_EQ(r.reward.goal, 0.0);
    EXPECT_EQ(r.reward.collision, 0.0);
    EXPECT_EQ(r.reward.boundary, 0.0);
  }
}

TEST(TrackingEnv, CaptureGivesGoalRewardAndSuccess) {
  const auto dir = tempDir("reward-g");
  TrackingEnv env(SceneAssets::build(loadScene(openScene(dir, "reward: {alpha_g: 77}\n"))));
  env.reset(1);
  GreedyAgent greedy;
  StepResult r;
  double goal = 0;
  while (!env.done()) {
    r = env.step(greedy.act(env));
    goal += r.reward.goal;
  }
  EXPECT_EQ(r.termination, Termination::Success);
  EXPECT_EQ(goal, 77.0);
  EXPECT_TRUE(env.record().success);
  EXPECT_EQ(env.record().targets_captured, 1);
  EXPECT_GT(env.record().path_length_m, 50.0);
}

TEST(TrackingEnv, CollisionTerminatesWithPenalty) {
  const auto dir = tempDir("reward-c");
  TrackingEnv env(
      SceneAssets::build(loadScene(openScene(dir,
                                             "obstacles:\n  - {type: box, size: [2, 40, 40], pose: "
                                             "{position: [30, 0, -25]}}\nreward: {alpha_c: 55}\n"))));
  env.reset(1);
  GreedyAgent greedy;
  StepResult r;
  while (!env.done()) r = env.step(greedy.act(env));
  EXPECT_EQ(r.termination, Termination::Collision);
  EXPECT_EQ(r.reward.collision, -55.0);
  EXPECT_TRUE(env.record().collision);
  EXPECT_EQ(env.record().min_clearance_m, 0.0);
  // The hull's nose was at the wall's face (x = 29) when the episode ended.
  EXPECT_NEAR(env.vehicle().p_W.x() + 0.665, 29.0, 1.2);
}

TEST(TrackingEnv, LeavingTheWorkspaceTerminatesWithPenalty) {
  const auto dir = tempDir("reward-b");
  TrackingEnv env(SceneAssets::build(loadScene(openScene(dir, "reward: {alpha_b: 33}\n"))));
  env.reset(1);
  HybridAction up;  // pitch up and run: leaves through the surface
  StepResult r;
  int steps = 0;
  while (!env.done()) {
    up.d = steps % 2 ? static_cast<int>(Maneuver::Pitch) : static_cast<int>(Maneuver::Accelerate);
    up.c = {1, 0, 1, 0};
    r = env.step(up);
    ++steps;
  }
  EXPECT_EQ(r.termination, Termination::OutOfBounds);
  EXPECT_EQ(r.reward.boundary, -33.0);
  EXPECT_GT(env.vehicle().p_W.z(), 0.0);
}

TEST(TrackingEnv, StepLimitEndsTheEpisode) {
  const auto dir = tempDir("limit");
  TrackingEnv env(SceneAssets::build(loadScene(openScene(dir, "episode: {max_steps: 17}\n"))));
  env.reset(3);
  StepResult r;
  while (!env.done()) r = env.step(HybridAction{});
  EXPECT_EQ(r.termination, Termination::StepLimit);
  EXPECT_EQ(env.record().steps, 17);
  EXPECT_THROW(env.step(HybridAction{}), std::logic_error);
}

TEST(TrackingEnv, SameSeedSameEpisodeAndSeedsDiffer) {
  auto assets = assetsFor("tracking_dense");
  TrackingEnv a(assets), b(assets);
  RandomAgent ra, rb;
  const EpisodeRecord x = runEpisode(a, ra, 42, 0);
  const EpisodeRecord y = runEpisode(b, rb, 42, 0);
  EXPECT_EQ(episodeCsvRow(x), episodeCsvRow(y));
  EXPECT_EQ(a.observation(), b.observation());
  const EpisodeRecord z = runEpisode(b, rb, 42, 1);
  EXPECT_NE(episodeCsvRow(x).substr(2), episodeCsvRow(z).substr(2));
}

TEST(TrackingEnv, MovingObstaclesMove) {
  auto assets = assetsFor("tracking_dense");
  const ObstacleAsset* drifter = nullptr;
  for (const auto& o : assets->obstacles())
    if (o.motion.type == ObstacleMotionType::Drift) drifter = &o;
  ASSERT_NE(drifter, nullptr);
  const Iso3 X0 = obstaclePoseAt(*drifter, 0, assets->scene().workspace);
  const Iso3 X1 = obstaclePoseAt(*drifter, 10, assets->scene().workspace);
  EXPECT_NEAR((X1.translation() - X0.translation()).norm(), 10 * drifter->motion.velocity_mps.norm(), 1e-9);
}

TEST(TrackingEnv, TargetsNeverEnterObstacles) {
  // Static obstacles only (tracking_18d): targets check every move against them.
  auto assets = assetsFor("tracking_18d");
  TrackingEnv env(assets);
  for (std::uint64_t seed : {1, 2}) {
    env.reset(seed);
    for (int i = 0; i < 300 && !env.done(); ++i) {
      env.step(HybridAction{});
      for (const auto& t : env.targets())
        EXPECT_FALSE(
            env.collision().inCollision(SceneAssets::kTargetQuery, Iso3(Eigen::Translation3d(t.p_W))));
    }
  }
}

// Sec. 5.1: s_noise "captures stochastic disturbances affecting sensing". The four n_* features are the
// sources of the same n(t) that perturbs every sensed range, so a linear map from them predicts the
// range error; the same map fitted to shuffled errors predicts nothing.
TEST(TrackingEnv, NoiseFeaturesPredictTheRealizedRangeError) {
  TrackingEnv env(assetsFor("tracking_18d"));
  const ObservationLayout& layout = env.layout();
  const int noise = static_cast<int>(FeatureGroup::Noise);
  ASSERT_EQ(layout.size[noise], 4);
  std::vector<std::array<double, 4>> features;
  std::vector<double> errors;
  RandomAgent random;
  GreedyAgent greedy;
  for (std::uint64_t seed = 1; features.size() < 4000; ++seed) {
    Agent& agent = seed % 2 ? static_cast<Agent&>(greedy) : static_cast<Agent&>(random);
    env.reset(seed);
    agent.beginEpisode(env, seed);
    while (!env.done()) {
      std::array<double, 4> f;
      for (int i = 0; i < 4; ++i) f[i] = env.observation()[layout.offset[noise] + i];
      features.push_back(f);
      errors.push_back(env.rangeError());
      env.step(agent.act(env));
    }
  }
  Eigen::MatrixXd X(features.size(), 4);
  Eigen::VectorXd y(errors.size());
  for (std::size_t i = 0; i < features.size(); ++i) {
    for (int k = 0; k < 4; ++k) X(i, k) = features[i][k];
    y(i) = errors[i];
  }
  EXPECT_GT(y.array().abs().maxCoeff(), 0.1) << "the scene has sensing noise";
  const double r2 = linearFitR2(X, y);
  std::printf("R^2 of the range error on the 4 noise features over %zu steps: %.3f\n", errors.size(), r2);
  EXPECT_GE(r2, 0.8);
  std::mt19937 shuffle(7);
  std::shuffle(errors.begin(), errors.end(), shuffle);
  for (std::size_t i = 0; i < errors.size(); ++i) y(i) = errors[i];
  const double r2_shuffled = linearFitR2(X, y);
  std::printf("R^2 with the errors shuffled: %.4f\n", r2_shuffled);
  EXPECT_LT(r2_shuffled, 0.01);
}

TEST(TrackingEnv, SensedPositionsLieOnTheLineOfSightAtTheNoisyRange) {
  TrackingEnv env(assetsFor("tracking_9d"));
  env.reset(3);
  for (int i = 0; i < 50 && !env.done(); ++i) env.step(HybridAction{});
  const Vec3 p_WA = env.vehicle().p_W;
  const int j = env.nearestTarget();
  ASSERT_GE(j, 0);
  const Vec3 p_WT = env.targets()[static_cast<std::size_t>(j)].p_W;
  const Vec3 p_WS = env.sensedTarget(j);
  ASSERT_NE(env.rangeError(), 0.0);
  EXPECT_NEAR((p_WS - p_WA).norm(), (p_WT - p_WA).norm() + env.rangeError(), 1e-9);
  EXPECT_NEAR((p_WS - p_WA).normalized().dot((p_WT - p_WA).normalized()), 1.0, 1e-12);
}
