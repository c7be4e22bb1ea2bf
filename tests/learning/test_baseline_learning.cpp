// Each baseline learns on scenes/learning_basic.yaml, under one seed policy for every learner: trained
// with seeds 1, 2 and 3 at the budget below, the median of the three greedy policies' mean returns over
// 50 evaluation episodes (seed 100001) is at least 20 above the random agent's on the same episodes
// (random: about -1, with 6% success). So two seeds of three must learn: no learner's test picks the
// seed it passes with. The budgets are the smallest that the measured seeds support (docs/results/
// learning.md has every seed's figure) and fit CI on 2 cores.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.h"

using namespace auvlab::test;

namespace {
struct Budget {
  const char* alias;
  int episodes;
  const char* params;  // extra --set arguments
};
constexpr int kSeeds[] = {1, 2, 3};

void PrintTo(const Budget& b, std::ostream* os) {
  *os << b.alias << ", " << b.episodes << " episodes, seeds 1-3";
}

struct Evaluation {
  double mean_return = 0, success_rate = 0;
};

Evaluation evaluate(const std::string& args, const std::filesystem::path& out) {
  auto [rc, text] =
      runAuvlab(args + " --episodes 50 --seed 100001 --no-trajectories --quiet --out " + out.string());
  EXPECT_EQ(rc, 0) << text;
  const auto summary = nlohmann::json::parse(readFile((out / "summary.json").string()));
  return {summary["mean_return"].get<double>(), summary["success_rate"].get<double>()};
}

class BaselineLearning : public ::testing::TestWithParam<Budget> {};
}  // namespace

TEST_P(BaselineLearning, MedianOfThreeSeedsBeatsTheRandomAgentClearly) {
  const Budget b = GetParam();
  const auto dir = tempDir(std::string("learn-") + b.alias);
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  const double random = evaluate("run " + scene + " --agent random", dir / "random").mean_return;
  std::vector<double> learned;
  for (int seed : kSeeds) {
    const auto train = dir / ("train-" + std::to_string(seed));
    auto [rc, out] =
        runAuvlab("train " + scene + " --agent " + b.alias + " --episodes " + std::to_string(b.episodes) +
                  " --seed " + std::to_string(seed) + " --quiet " + b.params + " --out " + train.string());
    ASSERT_EQ(rc, 0) << out;
    const Evaluation e = evaluate("run " + scene + " --agent " + b.alias + " " + b.params + " --checkpoint " +
                                      (train / "checkpoints").string(),
                                  dir / ("eval-" + std::to_string(seed)));
    learned.push_back(e.mean_return);
    std::cout << b.alias << " seed " << seed << ": mean return " << e.mean_return << ", success "
              << e.success_rate << " (random " << random << ")\n";
  }
  std::sort(learned.begin(), learned.end());
  EXPECT_GE(learned[1], random + 20.0) << "the median seed's mean return";
  std::filesystem::remove_all(dir);
}

// Budgets (2026-12-16, after the acoustic range-error sensing): ppo and ac need 3,000 episodes and sac
// 1,000 for two seeds of three to learn (at 1,000 / 1,000 / 400 their seeds 1-3 gave at most one).
INSTANTIATE_TEST_SUITE_P(Learners, BaselineLearning,
                         ::testing::Values(Budget{"dqn", 200, ""}, Budget{"mpdqn", 200, ""},
                                           Budget{"pdqn", 200, ""}, Budget{"ppo", 3000, ""},
                                           Budget{"sac", 1000, ""}, Budget{"ddpg", 400, ""},
                                           Budget{"trpo", 2000, ""}, Budget{"ac", 3000, ""}),
                         [](const auto& p) { return std::string(p.param.alias); });
