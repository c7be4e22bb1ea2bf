// Algorithm 1 on tiny problems with known answers: the critic regresses to terminal rewards, and the
// greedy discrete action follows the reward.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "auvlab/env/observation.h"
#include "dhea_mecd_learner.h"

using namespace auvlab;

TEST(DheaMecdUpdate, CriticLearnsTerminalRewardsAndGreedyFollowsThem) {
  const ObservationLayout layout = presetLayout(9);
  const std::vector<ParamValue> values = {{"warmup_steps", "64", {}},
                                          {"buffer_size", "2000", {}},
                                          {"dropout", "0", {}},
                                          {"epsilon_start", "0", {}},
                                          {"epsilon_min", "0", {}}};
  dhea::DheaMecdLearner learner(layout, ParamSet(dhea::declaredParams(), values, "test"));
  Rng rng(3);
  std::vector<double> obs(9), next(9);
  // One-step episodes: reward 1 for maneuver 2 (pitch), 0 for every other; terminal, so y = r.
  for (int i = 0; i < 1500; ++i) {
    for (auto& v : obs) v = rng.uniform(0.4, 0.6);
    next = obs;
    Transition t;
    t.observation = &obs;
    t.next_observation = &next;
    t.action.d = static_cast<int>(rng.below(kManeuvers));
    for (auto& c : t.action.c) c = rng.uniform(-1, 1);
    t.reward = t.action.d == 2 ? 1.0 : 0.0;
    t.terminal = true;
    learner.observe(t);
    learner.update();
  }
  int picked = 0;
  for (int i = 0; i < 20; ++i) {
    for (auto& v : obs) v = rng.uniform(0.4, 0.6);
    picked += learner.greedy(obs).d == 2;
  }
  EXPECT_GE(picked, 19) << "the greedy maneuver should be the rewarded one";
  const LearnerStats stats = learner.episodeStats();
  EXPECT_LT(stats.at("q_loss"), 0.05) << "the critic should fit y = r";
}

// The actor must learn a parameter that depends on the state: reward c1 * sign(feature 0) for the yaw
// maneuver (turn towards the side the target is on), one-step episodes.
TEST(DheaMecdUpdate, ActorLearnsAStateDependentParameter) {
  const ObservationLayout layout = presetLayout(9);
  const std::vector<ParamValue> values = {{"warmup_steps", "64", {}}, {"buffer_size", "4000", {}},
                                          {"dropout", "0", {}},       {"epsilon_start", "0", {}},
                                          {"epsilon_min", "0", {}},   {"encoder", "flat", {}},
                                          {"decision", "single", {}}};
  dhea::DheaMecdLearner learner(layout, ParamSet(dhea::declaredParams(), values, "test"));
  Rng rng(5);
  std::vector<double> obs(9), next(9);
  for (int i = 0; i < 3000; ++i) {
    for (auto& v : obs) v = rng.uniform(0.0, 1.0);
    next = obs;
    Transition t;
    t.observation = &obs;
    t.next_observation = &next;
    t.action.d = static_cast<int>(rng.below(kManeuvers));
    for (auto& c : t.action.c) c = rng.uniform(-1, 1);
    t.reward = t.action.d == 1 ? t.action.c[1] * (obs[0] > 0.5 ? 1.0 : -1.0) : 0.0;
    t.terminal = true;
    learner.observe(t);
    learner.update();
  }
  int agree = 0, yaw = 0;
  for (int i = 0; i < 100; ++i) {
    for (auto& v : obs) v = rng.uniform(0.0, 1.0);
    if (std::abs(obs[0] - 0.5) < 0.1) continue;
    const HybridAction a = learner.greedy(obs);
    ++yaw;
    agree += (a.c[1] > 0) == (obs[0] > 0.5);
  }
  EXPECT_GE(agree, yaw * 9 / 10) << "the yaw parameter should follow the side of feature 0";
}
