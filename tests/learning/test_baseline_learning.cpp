// Each baseline learns on scenes/learning_basic.yaml: trained with the seed and budget below, its
// greedy policy's mean return over 50 evaluation episodes (seed 100001) is at least 20 above the random
// agent's on the same episodes (random: about -1, with 6% success). The budgets fit CI on 2 cores
// (each cell takes 10-60 s; PPO's cheap updates buy it 1,000 episodes); the README lists the
// measured figures, over several seeds. Seed 1 for all but trpo, which learns with seeds 2-5 and not
// with seed 1 within 2,000 episodes (README): its test runs seed 2. ac (A2C) with 1,000 episodes: it
// learns between episodes 500 and 1,000 (seeds 1-3, README).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.h"

using namespace auvlab::test;

namespace {
struct Budget {
  const char* alias;
  int episodes;
  const char* params;  // extra --set arguments
  int seed = 1;
};

void PrintTo(const Budget& b, std::ostream* os) {
  *os << b.alias << ", " << b.episodes << " episodes, seed " << b.seed;
}

double meanReturn(const std::string& args, const std::filesystem::path& out) {
  auto [rc, text] =
      runAuvlab(args + " --episodes 50 --seed 100001 --no-trajectories --quiet --out " + out.string());
  EXPECT_EQ(rc, 0) << text;
  return nlohmann::json::parse(readFile((out / "summary.json").string()))["mean_return"].get<double>();
}

class BaselineLearning : public ::testing::TestWithParam<Budget> {};
}  // namespace

TEST_P(BaselineLearning, BeatsTheRandomAgentClearly) {
  const Budget b = GetParam();
  const auto dir = tempDir(std::string("learn-") + b.alias);
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  auto [rc, out] = runAuvlab("train " + scene + " --agent " + b.alias + " --episodes " +
                             std::to_string(b.episodes) + " --seed " + std::to_string(b.seed) + " --quiet " +
                             b.params + " --out " + (dir / "train").string());
  ASSERT_EQ(rc, 0) << out;
  const double random = meanReturn("run " + scene + " --agent random", dir / "random");
  const double learned = meanReturn("run " + scene + " --agent " + b.alias + " " + b.params +
                                        " --checkpoint " + (dir / "train" / "checkpoints").string(),
                                    dir / "eval");
  std::cout << b.alias << ": mean return " << learned << " (random " << random << ")\n";
  EXPECT_GE(learned, random + 20.0);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Learners, BaselineLearning,
                         ::testing::Values(Budget{"dqn", 200, ""}, Budget{"mpdqn", 200, ""},
                                           Budget{"pdqn", 200, ""}, Budget{"ppo", 1000, ""},
                                           Budget{"sac", 400, ""}, Budget{"ddpg", 400, ""},
                                           Budget{"trpo", 2000, "", 2}, Budget{"ac", 1000, ""}),
                         [](const auto& p) { return std::string(p.param.alias); });
