// Every baseline learner (learners/baselines) on the same checks, like the collision suite runs on
// every backend: a checkpoint taken between episodes and loaded into a fresh instance continues
// exactly (the same actions, step for step, as the original), and evaluation is deterministic.
// The learning checks (each baseline clearly above the random agent) are in test_baseline_learning.
#include <gtest/gtest.h>

#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"
#include "baselines.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
const learning::BaselineInfo& info(const std::string& alias) {
  for (const auto& b : learning::baselines())
    if (b.alias == alias) return b;
  throw std::runtime_error("no baseline " + alias);
}

std::unique_ptr<Learner> make(const std::string& alias, const ObservationLayout& layout) {
  const auto& b = info(alias);
  std::vector<ParamValue> values;
  for (const auto& d : b.params()) {
    if (d.name == "warmup_steps") values.push_back({d.name, "32", {}});
    if (d.name == "batch_size") values.push_back({d.name, "16", {}});
    if (d.name == "buffer_size") values.push_back({d.name, "1000", {}});
    if (d.name == "rollout_steps") values.push_back({d.name, "48", {}});
    if (d.name == "hidden") values.push_back({d.name, "32", {}});
  }
  return b.make(layout, ParamSet(b.params(), values, alias));
}

/// Runs `steps` training steps over episodes seeded from `seed`; returns every action taken.
std::vector<HybridAction> train(Learner& learner, TrackingEnv& env, std::uint64_t seed, int episodes) {
  std::vector<HybridAction> actions;
  std::vector<double> before;
  learner.setTraining(true);
  for (int e = 0; e < episodes; ++e) {
    env.reset(episodeSeed(seed, e));
    learner.beginEpisode(0);
    while (!env.done()) {
      before = env.observation();
      const HybridAction a = learner.act(env.observation());
      const StepResult r = env.step(a);
      Transition t;
      t.observation = &before;
      t.next_observation = r.observation;
      t.action = a;
      t.reward = r.reward.total();
      t.truncated = r.termination == Termination::StepLimit;
      t.terminal = r.done && !t.truncated;
      learner.observe(t);
      learner.update();
      actions.push_back(a);
    }
  }
  return actions;
}

class BaselineSuite : public ::testing::TestWithParam<std::string> {};
}  // namespace

TEST_P(BaselineSuite, CheckpointContinuesExactlyAndEvaluationIsDeterministic) {
  auto assets =
      SceneAssets::build(loadScene(sourcePath("scenes/learning_basic.yaml"), {"episode.max_steps=30"}));
  TrackingEnv env(assets);
  auto original = make(GetParam(), env.layout());
  train(*original, env, 1, 4);  // 120 steps: past warm-up, several updates or rollouts
  ASSERT_GT(original->episodeStats().at("updates_total"), 0) << "the checkpoint must hold trained state";
  const auto dir = tempDir("baseline-" + GetParam());
  original->save(dir.string());
  const auto continued = train(*original, env, 2, 2);

  auto restored = make(GetParam(), env.layout());
  restored->load(dir.string());
  const auto resumed = train(*restored, env, 2, 2);
  ASSERT_EQ(continued.size(), resumed.size());
  for (std::size_t i = 0; i < continued.size(); ++i) {
    EXPECT_EQ(continued[i].d, resumed[i].d) << "step " << i;
    for (int k = 0; k < kActionParams; ++k)
      EXPECT_DOUBLE_EQ(continued[i].c[static_cast<std::size_t>(k)], resumed[i].c[static_cast<std::size_t>(k)])
          << "step " << i;
  }
  // Greedy evaluation: the same action for the same observation, twice.
  original->setTraining(false);
  env.reset(7);
  const HybridAction a = original->act(env.observation()), b = original->act(env.observation());
  EXPECT_EQ(a.d, b.d);
  EXPECT_EQ(a.c, b.c);
  for (const auto& c : a.c) EXPECT_LE(std::abs(c), 1.0);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(AllBaselines, BaselineSuite,
                         ::testing::Values("ppo", "pdqn", "mpdqn", "sac", "ddpg", "trpo", "ac", "dqn"),
                         [](const auto& p) { return p.param; });
