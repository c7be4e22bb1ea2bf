// DHEA-MECD learns: trained on scenes/learning_basic.yaml (one slow target, one pillar, 80-step
// episodes) with the default parameters, its greedy policy succeeds in at least 80% of 50 evaluation
// episodes it never trained on. Seed 1 for training (episodes and network), seed 100001 for evaluation;
// budget 400 training episodes (about 19,000 environment steps and updates, about 3 minutes on one
// core). With MP-DQN's schedule as the tuned default (6834a26) seeds 1-3 reach 98 / 88 / 96%
// (docs/results/learning.md); with the round-1 schedule and the new encoder start (88d2ffe) 98 / 98 /
// 100%, before that 90 / 80 / 84%.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.h"

using namespace auvlab::test;

TEST(DheaMecdLearning, ReachesEightyPercentSuccessOnTheLearningScene) {
  const auto dir = tempDir("dhea-learning");
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  auto [rc, out] = runAuvlab("train " + scene + " --agent dhea_mecd --episodes 400 --seed 1 --quiet --out " +
                             (dir / "train").string());
  ASSERT_EQ(rc, 0) << out;
  std::tie(rc, out) = runAuvlab(
      "run " + scene + " --agent dhea_mecd --checkpoint " + (dir / "train").string() +
      "/checkpoints --episodes 50 --seed 100001 --no-trajectories --quiet --out " + (dir / "eval").string());
  ASSERT_EQ(rc, 0) << out;
  const auto summary = nlohmann::json::parse(readFile((dir / "eval" / "summary.json").string()));
  const double success = summary["success_rate"].get<double>();
  std::cout << "greedy evaluation: success " << success << ", collision " << summary["collision_rate"]
            << ", mean path " << summary["mean_path_length_m"] << " m\n";
  EXPECT_GE(success, 0.8);
  std::filesystem::remove_all(dir);
}
