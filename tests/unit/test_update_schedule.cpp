// The update schedule every off-policy learner shares (learners/common/update_schedule.h, SB3's
// train_freq / gradient_steps): after warm-up, `gradient_steps` updates exactly on every
// `train_every`-th environment step and none in between, counted in the learner's statistics; the
// defaults are the paper's one update per step. One suite over every replay learner, LibTorch on CPU.
#include <gtest/gtest.h>

#include "auvlab/run/episode_runner.h"
#include "auvlab/run/trainer.h"
#include "auvlab/scene/scene_loader.h"
#include "baselines.h"
#include "dhea_mecd_learner.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
std::vector<ParamDecl> declared(const std::string& alias) {
  if (alias == "dhea_mecd") return dhea::declaredParams("dhea_mecd");
  for (const auto& b : learning::baselines())
    if (b.alias == alias) return b.params();
  throw std::runtime_error("no learner " + alias);
}

std::unique_ptr<Learner> make(const std::string& alias, const ObservationLayout& layout,
                              std::vector<ParamValue> values) {
  const ParamSet p(declared(alias), std::move(values), alias);
  std::unique_ptr<Learner> learner;
  if (alias == "dhea_mecd") learner = std::make_unique<dhea::DheaMecdLearner>(layout, p);
  for (const auto& b : learning::baselines())
    if (b.alias == alias) learner = b.make(layout, p);
  if (!learner) throw std::runtime_error("no learner " + alias);
  learner->applyComputeSettings();  // as a job does
  return learner;
}

/// The update count trainingStep reports at each of `steps` training steps (episodes back to back).
std::vector<int> updatesPerStep(Learner& learner, TrackingEnv& env, int steps) {
  std::vector<int> counts;
  std::vector<double> scratch;
  learner.setTraining(true);
  for (int episode = 0; static_cast<int>(counts.size()) < steps; ++episode) {
    env.reset(episodeSeed(7, episode));
    learner.beginEpisode(0);
    while (!env.done() && static_cast<int>(counts.size()) < steps)
      counts.push_back(trainingStep(env, learner, scratch));
  }
  return counts;
}

/// Gradient updates done so far, as the learner counts them.
long updatesDone(Learner& learner) {
  if (auto* dhea = dynamic_cast<dhea::DheaMecdLearner*>(&learner)) return dhea->updates();
  return static_cast<long>(learner.episodeStats().at("updates_total"));
}

class UpdateScheduleSuite : public ::testing::TestWithParam<std::string> {};
}  // namespace

TEST_P(UpdateScheduleSuite, GradientStepsFallOnEveryTrainEveryStepAfterWarmup) {
  auto assets =
      SceneAssets::build(loadScene(sourcePath("scenes/learning_basic.yaml"), {"episode.max_steps=25"}));
  TrackingEnv env(assets);
  const int warmup = 20, every = 4, gradient_steps = 3, steps = 60;
  auto learner = make(GetParam(), env.layout(),
                      {{"warmup_steps", std::to_string(warmup), {}},
                       {"batch_size", "8", {}},
                       {"buffer_size", "1000", {}},
                       {"n_step", "1", {}},
                       {"train_every", std::to_string(every), {}},
                       {"gradient_steps", std::to_string(gradient_steps), {}}});
  const std::vector<int> counts = updatesPerStep(*learner, env, steps);
  long total = 0;
  for (int k = 0; k < steps; ++k) {
    const long env_steps = k + 1;  // transitions observed (n_step 1: one replay row each)
    const int expected = env_steps >= warmup && env_steps % every == 0 ? gradient_steps : 0;
    EXPECT_EQ(counts[static_cast<std::size_t>(k)], expected) << "step " << env_steps;
    total += counts[static_cast<std::size_t>(k)];
  }
  EXPECT_EQ(total, (steps / every - (warmup - 1) / every) * gradient_steps);
  EXPECT_EQ(updatesDone(*learner), total);
}

TEST_P(UpdateScheduleSuite, DefaultIsOneUpdatePerStepAsInAlgorithm1) {
  auto assets =
      SceneAssets::build(loadScene(sourcePath("scenes/learning_basic.yaml"), {"episode.max_steps=25"}));
  TrackingEnv env(assets);
  auto learner = make(GetParam(), env.layout(),
                      {{"warmup_steps", "10", {}},
                       {"batch_size", "8", {}},
                       {"buffer_size", "1000", {}},
                       {"n_step", "1", {}}});
  const std::vector<int> counts = updatesPerStep(*learner, env, 30);
  for (int k = 0; k < 30; ++k) EXPECT_EQ(counts[static_cast<std::size_t>(k)], k + 1 >= 10 ? 1 : 0) << k;
}

INSTANTIATE_TEST_SUITE_P(ReplayLearners, UpdateScheduleSuite,
                         ::testing::Values("dqn", "pdqn", "mpdqn", "ddpg", "sac", "dhea_mecd"),
                         [](const auto& p) { return p.param; });
