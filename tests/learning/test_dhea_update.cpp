// Algorithm 1 on tiny problems with known answers: the critic regresses to terminal rewards, the
// greedy discrete action follows the reward, and a step-limit end bootstraps unless it is terminal.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "auvlab/env/observation.h"
#include "dhea_mecd_learner.h"

using namespace auvlab;

namespace {
/// Greedy-only learner (epsilon 0, no dropout) on the 9-feature layout, plus `extra` parameters.
std::unique_ptr<dhea::DheaMecdLearner> quietLearner(std::vector<ParamValue> extra) {
  std::vector<ParamValue> values = {
      {"warmup_steps", "64", {}}, {"dropout", "0", {}}, {"epsilon_start", "0", {}}, {"epsilon_min", "0", {}}};
  values.insert(values.end(), extra.begin(), extra.end());
  auto learner = std::make_unique<dhea::DheaMecdLearner>(presetLayout(9),
                                                         ParamSet(dhea::declaredParams(), values, "test"));
  learner->applyComputeSettings();  // as a job does: the thread count and denormals it was measured with
  return learner;
}

/// How each one-step episode ends: in a terminal state, or at the step limit (truncated).
enum class End { Terminal, StepLimit };

/// Feeds `n` one-step transitions (each ending as `end` says) with observations uniform in [lo, hi],
/// a uniform hybrid action and the reward `reward(obs, action)`, updating after each.
template <class Reward>
void feedOneStepEpisodes(dhea::DheaMecdLearner& learner, Rng& rng, int n, double lo, double hi, Reward reward,
                         End end = End::Terminal) {
  std::vector<double> obs(9), next(9);
  for (int i = 0; i < n; ++i) {
    for (auto& v : obs) v = rng.uniform(lo, hi);
    next = obs;
    Transition t;
    t.observation = &obs;
    t.next_observation = &next;
    t.action.d = static_cast<int>(rng.below(kManeuvers));
    for (auto& c : t.action.c) c = rng.uniform(-1, 1);
    t.reward = reward(obs, t.action);
    t.terminal = end == End::Terminal;
    t.truncated = end == End::StepLimit;
    learner.observe(t);
    learner.update();
  }
}
}  // namespace

TEST(DheaMecdUpdate, CriticLearnsTerminalRewardsAndGreedyFollowsThem) {
  auto learner = quietLearner({{"buffer_size", "2000", {}}});
  Rng rng(3);
  std::vector<double> obs(9);
  // One-step episodes: reward 1 for maneuver 2 (pitch), 0 for every other; terminal, so y = r.
  feedOneStepEpisodes(*learner, rng, 1500, 0.4, 0.6,
                      [](const std::vector<double>&, const HybridAction& a) { return a.d == 2 ? 1.0 : 0.0; });
  int picked = 0;
  for (int i = 0; i < 20; ++i) {
    for (auto& v : obs) v = rng.uniform(0.4, 0.6);
    picked += learner->greedy(obs).d == 2;
  }
  EXPECT_GE(picked, 19) << "the greedy maneuver should be the rewarded one";
  const LearnerStats stats = learner->episodeStats();
  EXPECT_LT(stats.at("q_loss"), 0.05) << "the critic should fit y = r";
}

// A step-limit end is not terminal: its target bootstraps from s' (y = r + gamma max Q'(s')), unless
// `truncation: terminal` stores it as terminal (y = r). On self-loops with reward 1 the first lifts Q
// towards 1 / (1 - gamma) = 20; the second fits Q = 1.
TEST(DheaMecdUpdate, AStepLimitEndBootstrapsFromTheNextStateUnlessTruncationIsTerminal) {
  const auto greedyQ = [](const char* truncation) {
    auto learner = quietLearner({{"buffer_size", "2000", {}},
                                 {"n_step", "1", {}},
                                 {"tau", "0.05", {}},
                                 {"truncation", truncation, {}}});
    Rng rng(3);
    feedOneStepEpisodes(
        *learner, rng, 800, 0.4, 0.6, [](const std::vector<double>&, const HybridAction&) { return 1.0; },
        End::StepLimit);
    const std::vector<double> q = learner->qValues(std::vector<double>(9, 0.5));
    return *std::max_element(q.begin(), q.end());
  };
  EXPECT_NEAR(greedyQ("terminal"), 1.0, 0.2);
  EXPECT_GT(greedyQ("bootstrap"), 1.5);
}

// The actor must learn a parameter that depends on the state: reward c1 * sign(feature 0) for the yaw
// maneuver (turn towards the side the target is on), one-step episodes; reading the embedding z
// (Eq. 24) or, with `actor_input: observation`, the observation itself.
class ActorInputs : public testing::TestWithParam<const char*> {};

TEST_P(ActorInputs, ActorLearnsAStateDependentParameter) {
  auto learner = quietLearner({{"buffer_size", "4000", {}},
                               {"encoder", "flat", {}},
                               {"decision", "single", {}},
                               {"actor_input", GetParam(), {}}});
  Rng rng(5);
  std::vector<double> obs(9);
  feedOneStepEpisodes(*learner, rng, 3000, 0.0, 1.0, [](const std::vector<double>& o, const HybridAction& a) {
    return a.d == 1 ? a.c[1] * (o[0] > 0.5 ? 1.0 : -1.0) : 0.0;
  });
  int agree = 0, yaw = 0;
  for (int i = 0; i < 100; ++i) {
    for (auto& v : obs) v = rng.uniform(0.0, 1.0);
    if (std::abs(obs[0] - 0.5) < 0.1) continue;
    const HybridAction a = learner->greedy(obs);
    ++yaw;
    agree += (a.c[1] > 0) == (obs[0] > 0.5);
  }
  EXPECT_GE(agree, yaw * 9 / 10) << "the yaw parameter should follow the side of feature 0";
}

INSTANTIATE_TEST_SUITE_P(DheaMecdUpdate, ActorInputs, testing::Values("embedding", "observation"));

// A non-finite loss (here a NaN reward) stops the update with an error naming it, and a learner whose
// parameters went non-finite refuses to write a checkpoint (the trainer keeps the last good one).
TEST(DheaMecdUpdate, NonFiniteLossStopsTheUpdateAndNoCheckpointIsWrittenOfIt) {
  auto learner =
      quietLearner({{"buffer_size", "500", {}}, {"warmup_steps", "16", {}}, {"batch_size", "16", {}}});
  Rng rng(9);
  feedOneStepEpisodes(*learner, rng, 40, 0.0, 1.0,
                      [](const std::vector<double>&, const HybridAction&) { return 0.5; });
  const auto good =
      std::filesystem::temp_directory_path() / ("auvlab-nan-good-" + std::to_string(::getpid()));
  learner->save(good.string());  // finite so far
  EXPECT_TRUE(std::filesystem::exists(good / "networks.pt"));
  try {
    feedOneStepEpisodes(*learner, rng, 40, 0.0, 1.0,
                        [](const std::vector<double>&, const HybridAction&) { return std::nan(""); });
    FAIL() << "a NaN reward must stop training";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite loss"), std::string::npos) << e.what();
  }
  const auto bad = std::filesystem::temp_directory_path() / ("auvlab-nan-bad-" + std::to_string(::getpid()));
  try {
    learner->save(bad.string());
    FAIL() << "non-finite parameters must not be checkpointed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite parameter"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(bad / "networks.pt"));
  std::filesystem::remove_all(good);
  std::filesystem::remove_all(bad);
}

// threads = 2 runs the target pass on LibTorch's inter-op pool beside the online pass; it must compute
// exactly what one thread computes (oneDNN's GEMMs run on each thread's own OpenMP thread count).
TEST(DheaMecdUpdate, TwoThreadsUpdateBitForBitAsOne) {
  std::vector<std::unique_ptr<dhea::DheaMecdLearner>> learners;
  for (const char* threads : {"1", "2"}) {
    learners.push_back(quietLearner({{"buffer_size", "1000", {}}, {"threads", threads, {}}}));
    Rng rng(11);
    feedOneStepEpisodes(*learners.back(), rng, 200, 0.0, 1.0,
                        [](const std::vector<double>& o, const HybridAction& a) { return o[0] * a.c[0]; });
  }
  Rng rng(12);
  std::vector<double> obs(9);
  for (int i = 0; i < 20; ++i) {
    for (auto& v : obs) v = rng.uniform(0.0, 1.0);
    const HybridAction one = learners[0]->greedy(obs), two = learners[1]->greedy(obs);
    EXPECT_EQ(one.d, two.d);
    for (int k = 0; k < kActionParams; ++k)
      EXPECT_EQ(one.c[k], two.c[k]) << "observation " << i << ", c" << k;
  }
  EXPECT_EQ(learners[0]->episodeStats().at("q_loss"), learners[1]->episodeStats().at("q_loss"));
}

// A second learner built halfway through the first one's training (it reseeds torch's default
// generator to initialize its networks) does not move the first one's streams: dropout draws from
// the learner's own generator (issue 14).
TEST(DheaMecdUpdate, ASecondLearnerLeavesTheFirstOnesStreamsAlone) {
  const std::vector<ParamValue> with_dropout = {{"buffer_size", "500", {}}, {"dropout", "0.2", {}}};
  const auto rewardPitch = [](const std::vector<double>&, const HybridAction& a) {
    return a.d == 2 ? 1.0 : 0.0;
  };
  const auto train = [&](bool build_another_halfway) {
    auto learner = quietLearner(with_dropout);
    Rng rng(7);
    feedOneStepEpisodes(*learner, rng, 100, 0.0, 1.0, rewardPitch);
    if (build_another_halfway) {
      quietLearner({{"seed", "5", {}}, {"dropout", "0.2", {}}});
      torch::manual_seed(99);  // and anyone else's use of the default generator changes nothing either
    }
    feedOneStepEpisodes(*learner, rng, 100, 0.0, 1.0, rewardPitch);
    return learner->episodeStats().at("q_loss");
  };
  const double alone = train(false), beside_another = train(true);
  EXPECT_GT(alone, 0.0);
  EXPECT_EQ(alone, beside_another) << "the second learner changed the first one's training";
}

namespace {
/// td and w as a replayed minibatch gives them: TD errors of either sign, importance weights in (0, 1].
std::pair<torch::Tensor, torch::Tensor> tdAndWeights(int64_t batch) {
  torch::manual_seed(static_cast<uint64_t>(batch));
  return {torch::randn({batch}) * 3.0, torch::rand({batch}) * 0.9 + 0.1};
}
}  // namespace

TEST(DheaMecdUpdate, TheCriticLossGradientWrittenOutIsAutogradsBitForBit) {
  for (const int64_t batch : {64, 7, 1}) {
    const auto [td_value, w] = tdAndWeights(batch);
    const torch::Tensor y = torch::randn({batch}), q = (y - td_value).detach().requires_grad_(true);
    const torch::Tensor td = y - q;
    (w * td.pow(2)).mean().backward();
    const torch::Tensor written = learning::tdLossGradient(td.detach(), w);
    EXPECT_TRUE(torch::equal(written, q.grad()))
        << "batch " << batch << ": largest difference " << (written - q.grad()).abs().max().item<float>();
  }
}

TEST(DheaMecdUpdate, InvertingGradientsAsOneLoopRoundsAsTheOpForm) {
  torch::manual_seed(5);
  const torch::Tensor g = torch::randn({64, 4}), c = torch::rand({64, 4}) * 2.0 - 1.0;
  const torch::Tensor ops = -g * torch::where(g > 0, (1.0 - c) / 2.0, (c + 1.0) / 2.0);
  EXPECT_TRUE(torch::equal(learning::invertedGradient(g, c), ops));
  // Non-float input keeps the op form.
  EXPECT_TRUE(torch::allclose(learning::invertedGradient(g.to(torch::kFloat64), c.to(torch::kFloat64)),
                              ops.to(torch::kFloat64)));
}
