// The fallback supervisor: a scripted agent that drives straight at a rock collides without the
// supervisor and does not with it; along a path that is safe throughout it never takes over, though it
// predicts; the adversary and the random agent neither collide nor leave the workspace on a scripted
// obstacle field with current and noise; scenes that break the guarantee's preconditions are named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>

#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/supervisor/supervisor.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
/// Full speed ahead, whatever is there.
class StraightAgent final : public Agent {
 public:
  std::string name() const override { return "straight"; }
  HybridAction act(const AgentView&) override {
    HybridAction a;
    a.d = static_cast<int>(Maneuver::Accelerate);
    a.c[0] = 1.0;
    return a;
  }
};

std::string rockScene(const std::filesystem::path& dir, bool rock) {
  return writeFile(dir / "rock.yaml", std::string(R"(workspace: {min: [-100, -100, -50], max: [100, 100, 0]}
auv: {start: {position: [-60, 0, -25], yaw_deg: 0}}
targets: {count: 1, spawn_min: [70, -5, -26], spawn_max: [80, 5, -24], min_start_distance_m: 10,
          motion: {type: random_waypoint, speed_mps: 0.0}}
episode: {max_steps: 300}
current: {enabled: false}
noise: {enabled: false}
)") + (rock ? "obstacles:\n  - {name: rock, type: sphere, radius_m: 6, pose: {position: [0, 0, -25]}}\n"
            : ""));
}
}  // namespace

TEST(Supervisor, StraightAtARockCollidesWithoutAndNotWithTheSupervisor) {
  const auto dir = tempDir("supervisor");
  auto assets = SceneAssets::build(loadScene(rockScene(dir, true)));
  TrackingEnv env(assets);
  StraightAgent straight;
  const EpisodeRecord alone = runEpisode(env, straight, 1, 0);
  EXPECT_TRUE(alone.collision);

  PluginRegistry registry;
  SupervisedAgent supervised(std::make_unique<StraightAgent>(),
                             registry.makePlanner("rrtconnect", {}, assets), assets);
  for (int episode = 0; episode < 5; ++episode) {
    const EpisodeRecord guarded = runEpisode(env, supervised, 1, episode);
    EXPECT_FALSE(guarded.collision) << "episode " << episode;
    EXPECT_GE(guarded.interventions, 1);
    EXPECT_GT(guarded.steps_overridden, 0);
    EXPECT_GT(guarded.min_clearance_m, 0.0);
  }
}

TEST(Supervisor, DoesNotInterveneAlongAPathThatIsSafeThroughoutThoughItPredicts) {
  // Straight ahead at full speed, passing the rock 14 m to the side: within reach of every prediction
  // (so the open-water shortcut does not apply), and safe all the way.
  const auto dir = tempDir("supervisor-pass");
  const std::string scene =
      writeFile(dir / "pass.yaml", std::string(R"(workspace: {min: [-100, -100, -50], max: [100, 100, 0]}
auv: {start: {position: [-60, 0, -25], yaw_deg: 0}}
targets: {count: 1, spawn_min: [70, -5, -26], spawn_max: [80, 5, -24], min_start_distance_m: 10,
          motion: {type: random_waypoint, speed_mps: 0.0}}
episode: {max_steps: 120}
obstacles:
  - {name: rock, type: sphere, radius_m: 6, pose: {position: [0, 20, -25]}}
)"));
  auto assets = SceneAssets::build(loadScene(scene));
  TrackingEnv env(assets);
  PluginRegistry registry;
  SupervisedAgent supervised(std::make_unique<StraightAgent>(),
                             registry.makePlanner("rrtconnect", {}, assets), assets);
  for (int episode = 0; episode < 5; ++episode) {
    const long before = supervised.predictions();
    const EpisodeRecord r = runEpisode(env, supervised, 3, episode);
    EXPECT_FALSE(r.collision) << "episode " << episode;
    EXPECT_GT(r.min_clearance_m, 5.0);
    EXPECT_EQ(r.interventions, 0) << "episode " << episode;
    EXPECT_EQ(r.steps_overridden, 0);
    EXPECT_GT(supervised.predictions() - before, 20) << "the predictor must have run";
  }
}

TEST(Supervisor, NeverTakesOverInOpenWaterAndIsEnabledFromTheScene) {
  const auto dir = tempDir("supervisor-open");
  auto assets = SceneAssets::build(loadScene(rockScene(dir, false), {"supervisor.enabled=true"}));
  PluginRegistry registry;
  AgentConfig config;
  config.name = "greedy";
  auto agent = makeJobAgent(registry, config, assets);  // supervised because the scene enables it
  EXPECT_EQ(agent->name(), "greedy+supervisor");
  TrackingEnv env(assets);
  const EpisodeRecord r = runEpisode(env, *agent, 2, 0);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.interventions, 0);
  EXPECT_EQ(r.steps_overridden, 0);
}

namespace {
/// A small obstacle field with walls close by, the current and the four noise sources on.
std::string obstacleField(const std::filesystem::path& dir) {
  std::string text = R"(workspace: {min: [-60, -60, -40], max: [60, 60, 0]}
auv: {start: {position: [-45, -45, -20], yaw_deg: 45}}
targets: {count: 2, spawn_min: [20, 20, -30], spawn_max: [50, 50, -10], min_start_distance_m: 10,
          motion: {type: random_waypoint, speed_mps: 0.3}}
episode: {max_steps: 400}
current: {grid_counts: [2, 2, 1], mean_flow_mps: [0.1, 0.05, 0.0]}
obstacles:
)";
  // A 4 x 4 grid of alternating spheres, boxes and cylinders, 30 m apart, and one that drifts.
  const char* shapes[] = {"{type: sphere, radius_m: 5", "{type: box, size: [8, 8, 12]",
                          "{type: cylinder, radius_m: 3, length_m: 30"};
  int n = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j, ++n)
      text += "  - " + std::string(shapes[n % 3]) + ", name: o" + std::to_string(n) + ", pose: {position: [" +
              std::to_string(-45 + 30 * i) + ", " + std::to_string(-30 + 30 * j) + ", -20]}}\n";
  text +=
      "  - {type: sphere, radius_m: 3, name: drifter, pose: {position: [0, 0, -10]},\n"
      "     motion: {type: drift, velocity_mps: [0.3, -0.2, 0.0]}}\n";
  return writeFile(dir / "field.yaml", text);
}
}  // namespace

TEST(Supervisor, NeitherTheAdversaryNorTheRandomAgentCollidesOrLeavesTheWorkspace) {
  const auto dir = tempDir("supervisor-field");
  auto assets = SceneAssets::build(loadScene(obstacleField(dir), {"supervisor.enabled=true"}));
  PluginRegistry registry;
  TrackingEnv env(assets);
  for (const char* name : {"adversary", "random"}) {
    AgentConfig config;
    config.name = name;
    auto agent = makeJobAgent(registry, config, assets);
    int collisions = 0, exits = 0, interventions = 0;
    constexpr int kEpisodes = 150;
    for (int episode = 0; episode < kEpisodes; ++episode) {
      const EpisodeRecord r = runEpisode(env, *agent, 11, episode);
      collisions += r.collision;
      exits += r.out_of_bounds;
      interventions += r.interventions;
    }
    EXPECT_EQ(collisions, 0) << name << ": " << kEpisodes << " episodes";
    EXPECT_EQ(exits, 0) << name;
    EXPECT_GT(interventions, 0) << name << ": the scene must make the supervisor work";
  }
}

TEST(Supervisor, WithoutItTheAdversaryCollidesOnTheSameField) {
  // The control: the field is dangerous for this agent, so the test above says something.
  const auto dir = tempDir("supervisor-field-off");
  auto assets = SceneAssets::build(loadScene(obstacleField(dir)));
  PluginRegistry registry;
  TrackingEnv env(assets);
  AgentConfig config;
  config.name = "adversary";
  auto agent = makeJobAgent(registry, config, assets);
  int ended_badly = 0;
  for (int episode = 0; episode < 10; ++episode) {
    const EpisodeRecord r = runEpisode(env, *agent, 11, episode);
    ended_badly += r.collision || r.out_of_bounds;
  }
  EXPECT_EQ(ended_badly, 10);
}

TEST(Supervisor, TheShippedScenesEpisodesThatOnceEndedOnAnObstacleNowKeepClear) {
  // The five episodes of docs/supervisor.md's seed-1 runs that collided (2026-12-17 to -21): on the dense
  // field the adversary and the random agent were driven or drifted onto a wreck, their committed
  // backup grazing the margin by centimetres, so a shorter one was run instead; on tracking_36d the
  // random agent was pushed inside the margin over the seabed. Each is the episode `index` of a run
  // seeded with 1, as `auvlab run --seed 1` runs it.
  struct Case {
    const char* scene;
    const char* agent;
    int index;
  };
  PluginRegistry registry;
  std::map<std::string, std::shared_ptr<const SceneAssets>> built;  // one build per scene, not per case
  for (const Case& c : {Case{"tracking_dense", "adversary", 93}, Case{"tracking_dense", "adversary", 222},
                        Case{"tracking_dense", "adversary", 268}, Case{"tracking_dense", "random", 93},
                        Case{"tracking_36d", "random", 742}}) {
    auto& assets = built[c.scene];
    if (!assets)
      assets = SceneAssets::build(
          loadScene(sourcePath(std::string("scenes/") + c.scene + ".yaml"), {"supervisor.enabled=true"}));
    TrackingEnv env(assets);
    AgentConfig config;
    config.name = c.agent;
    auto agent = makeJobAgent(registry, config, assets);
    const EpisodeRecord r = runEpisode(env, *agent, 1, c.index);
    EXPECT_FALSE(r.collision) << c.scene << " " << c.agent << " episode " << c.index;
    EXPECT_FALSE(r.out_of_bounds) << c.scene << " " << c.agent << " episode " << c.index;
    EXPECT_GT(r.steps_overridden, 0) << "the episode must still make the supervisor work";
  }
}

TEST(SupervisorPreconditions, AStrongCurrentAShortHorizonAndAFastObstacleAreNamedAtTheirLines) {
  const auto dir = tempDir("supervisor-pre");
  const std::string file =
      writeFile(dir / "weak.yaml", std::string(R"(workspace: {min: [-150, -150, -80], max: [150, 150, 0]}
auv: {max_speed_mps: 1.0}
current:
  mean_flow_mps: [0.6, 0.0, 0.0]
supervisor:
  enabled: true
  horizon_s: 1.0
obstacles:
  - {name: fast, type: sphere, radius_m: 2, pose: {position: [0, 0, -20]},
     motion: {type: waypoints, speed_mps: 0.9, waypoints: [[0, 0, -20], [40, 0, -20]]}}
)"));
  const SceneConfig scene = loadScene(file);
  const auto warnings = checkSupervisorPreconditions(
      scene, [&](const std::string& key) { return locateSceneKey(file, {}, key); });
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_EQ(warnings[0].at.line, 7) << warnings[0].message;  // horizon_s
  EXPECT_NE(warnings[0].message.find("horizon_s"), std::string::npos);
  EXPECT_EQ(warnings[1].at.line, 4) << warnings[1].message;  // mean_flow_mps
  EXPECT_NE(warnings[1].message.find("current"), std::string::npos);
  EXPECT_EQ(warnings[2].at.line, 10) << warnings[2].message;  // the obstacle's motion
  EXPECT_NE(warnings[2].message.find("'fast'"), std::string::npos);
  for (const auto& w : warnings) EXPECT_EQ(w.at.file, file);
}

TEST(SupervisorPreconditions, EveryShippedSceneMeetsThem) {
  for (const char* name : {"default", "learning_basic", "small_open", "tracking_9d", "tracking_18d",
                           "tracking_27d", "tracking_36d", "tracking_dense"}) {
    const std::string file = sourcePath(std::string("scenes/") + name + ".yaml");
    const auto warnings = checkSupervisorPreconditions(
        loadScene(file), [&](const std::string& key) { return locateSceneKey(file, {}, key); });
    for (const auto& w : warnings) ADD_FAILURE() << name << ": " << w.at.str() << ": " << w.message;
  }
}
