// The fallback supervisor: a scripted agent that drives straight at a rock collides without the
// supervisor and does not with it; in open water the supervisor never takes over.
#include <gtest/gtest.h>
#include <unistd.h>

#include "auvlab/agents/supervisor.h"
#include "auvlab/plugin/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
/// Full speed ahead, whatever is there.
class StraightAgent final : public Agent {
 public:
  std::string name() const override { return "straight"; }
  HybridAction act(const TrackingEnv&) override {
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

TEST(Supervisor, NeverTakesOverInOpenWaterAndIsEnabledFromTheScene) {
  const auto dir = tempDir("supervisor-open");
  auto assets = SceneAssets::build(loadScene(rockScene(dir, false), {"supervisor.enabled=true"}));
  PluginRegistry registry;
  AgentConfig config;
  config.name = "greedy";
  auto agent = registry.makeAgent(config, assets);  // wrapped because the scene enables the supervisor
  EXPECT_EQ(agent->name(), "greedy+supervisor");
  TrackingEnv env(assets);
  const EpisodeRecord r = runEpisode(env, *agent, 2, 0);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.interventions, 0);
  EXPECT_EQ(r.steps_overridden, 0);
}
