// The experiment runner and the report: a 2 scenes x 2 agents x 2 seeds grid runs; the same grid
// interrupted mid-way and run again produces byte-identical episodes.csv files; the report writes every
// figure and a cell table whose numbers are the cells' summary.json; bad files fail with FILE:LINE:COL.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <nlohmann/json.hpp>
#include <thread>

#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
std::string tinyExperiment(const fs::path& dir) {
  return writeFile(dir / "tiny.yaml", R"(name: tiny
description: the runner's test grid
seeds: [1, 2]
train_episodes: 4
eval_episodes: 3
checkpoint_every: 2
scenes:
  - {file: )" + sourcePath("scenes/learning_basic.yaml") +
                                          R"(, label: s18, set: {episode.max_steps: 40}}
  - {file: )" + sourcePath("scenes/learning_basic.yaml") +
                                          R"(, label: s9, set: {episode.max_steps: 40, observation.preset: 9}}
agents:
  - {name: dhea_mecd, params: {warmup_steps: 40, batch_size: 16, buffer_size: 2000}}
  - {name: greedy}
)");
}

std::vector<fs::path> episodeFiles(const fs::path& root) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(root / "cells"))
    if (e.path().filename() == "episodes.csv") out.push_back(fs::relative(e.path(), root));
  std::sort(out.begin(), out.end());
  return out;
}

int doneCells(const fs::path& root) {
  int n = 0;
  if (!fs::exists(root / "cells")) return 0;
  for (const auto& e : fs::recursive_directory_iterator(root / "cells"))
    n += e.path().filename() == "cell.json";
  return n;
}
}  // namespace

TEST(Experiment, InterruptedAndResumedEqualsUninterruptedAndTheReportMatchesTheCells) {
  const fs::path dir = tempDir("experiment");
  const std::string file = tinyExperiment(dir);
  const fs::path a = dir / "a", b = dir / "b";
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + a.string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(doneCells(a), 8);

  // Interrupt a second run once its first cell is done, then run the same command again.
  const fs::path pid_file = dir / "pid";
  std::system((binaryPath("bin/auvlab") + " experiment " + file + " --out " + b.string() +
               " --jobs 1 --quiet > " + (dir / "b.log").string() + " 2>&1 & echo $! > " + pid_file.string())
                  .c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t pid = std::stoi(readFile(pid_file.string()));
  for (int i = 0; i < 600 && doneCells(b) < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGTERM);
  for (int i = 0; i < 200 && ::kill(pid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const int interrupted_at = doneCells(b);
  EXPECT_GE(interrupted_at, 1);
  EXPECT_LT(interrupted_at, 8) << "the run finished before it could be interrupted";
  std::tie(rc, out) = runAuvlab("experiment " + file + " --out " + b.string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(doneCells(b), 8);
  const auto files = episodeFiles(a);
  EXPECT_EQ(files.size(), 12u);  // 4 learner cells x (train + eval) + 4 greedy cells x eval
  EXPECT_EQ(files, episodeFiles(b));
  for (const auto& f : files) EXPECT_EQ(readFile((a / f).string()), readFile((b / f).string())) << f;

  // The report: every figure, and a table holding the cells' own numbers.
  std::tie(rc, out) = runAuvlab("report " + a.string());
  ASSERT_EQ(rc, 0) << out;
  const fs::path report = a / "report";
  for (const char* name :
       {"convergence", "path_length", "rates", "trajectories_s18_dhea_mecd", "trajectories_s9_greedy"})
    for (const char* ext : {".png", ".svg"})
      EXPECT_GT(fs::file_size(report / (std::string(name) + ext)), 1000u) << name << ext;
  EXPECT_NE(readFile((report / "report.md").string()).find("![Convergence"), std::string::npos);
  EXPECT_NE(readFile((report / "report.html").string()).find("<img src=\"rates.png\""), std::string::npos);
  std::stringstream cells(readFile((report / "cells.csv").string()));
  std::string line;
  std::getline(cells, line);
  EXPECT_EQ(line.rfind("scene,agent,seed,features,done,eval_episodes,success_rate,collision_rate", 0), 0u);
  int rows = 0;
  while (std::getline(cells, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 10u);
    const auto summary = nlohmann::json::parse(
        readFile((a / "cells" / f[0] / f[1] / ("seed-" + f[2]) / "eval" / "summary.json").string()));
    EXPECT_DOUBLE_EQ(std::stod(f[6]), summary["success_rate"].get<double>()) << line;
    EXPECT_DOUBLE_EQ(std::stod(f[7]), summary["collision_rate"].get<double>()) << line;
    EXPECT_DOUBLE_EQ(std::stod(f[9]), summary["mean_path_length_m"].get<double>()) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 8);
  fs::remove_all(dir);
}

TEST(Experiment, BadFilesFailBeforeAnyCellRunsWithTheirLocation) {
  const fs::path dir = tempDir("experiment-bad");
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  const std::string unknown_param =
      writeFile(dir / "p.yaml", "seeds: [1]\nscenes:\n  - {file: " + scene +
                                    "}\nagents:\n  - {name: dhea_mecd, params: {expertz: 3}}\n");
  auto [rc, out] = runAuvlab("experiment " + unknown_param + " --out " + (dir / "o").string());
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("p.yaml:5:"), std::string::npos) << out;
  EXPECT_NE(out.find("unknown parameter 'expertz'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "o" / "cells"));

  const std::string unknown_key =
      writeFile(dir / "k.yaml",
                "seeds: [1]\nscens: []\nscenes:\n  - {file: " + scene + "}\nagents:\n  - {name: greedy}\n");
  std::tie(rc, out) = runAuvlab("experiment " + unknown_key + " --out " + (dir / "o").string());
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("k.yaml:2:"), std::string::npos) << out;

  const std::string missing_scene = writeFile(
      dir / "m.yaml", "seeds: [1]\nscenes:\n  - {file: nowhere.yaml}\nagents:\n  - {name: greedy}\n");
  std::tie(rc, out) = runAuvlab("experiment " + missing_scene + " --out " + (dir / "o").string());
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("m.yaml:3:"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Experiment, ShippedExperimentFilesValidate) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(sourcePath("experiments"))) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    auto [rc, out] = runAuvlab("experiment " + e.path().string() + " --check --out " +
                               tempDir("experiment-check").string());
    EXPECT_EQ(rc, 0) << e.path() << "\n" << out;
  }
  EXPECT_GE(files, 3);  // demo, paper, paper-small
}
