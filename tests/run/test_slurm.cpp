// The Slurm backend of `auvlab experiment` against a real Slurm: the single-node cluster that
// scripts/slurm-local.sh starts for this suite (ctest fixture slurm_cluster, SLURM_CONF set by ctest).
// A grid submitted as a job array writes the same files as the local backend; a task requeued while
// it trains checkpoints, starts again and ends with the files of an uninterrupted run; resubmitting
// submits only what is neither done nor queued.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_json.h"
#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
std::string experimentFile(const fs::path& dir, const std::string& seeds, int train_episodes,
                           bool with_greedy) {
  return writeFile(dir / "grid.yaml",
                   "name: slurm-test\nseeds: " + seeds +
                       "\ntrain_episodes: " + std::to_string(train_episodes) +
                       "\neval_episodes: 3\ncheckpoint_every: 4\nscenes:\n  - {file: " +
                       sourcePath("scenes/learning_basic.yaml") +
                       ", label: s18, set: {episode.max_steps: 40}}\nagents:\n"
                       "  - {name: dhea_mecd, params: {warmup_steps: 40, batch_size: 16}}\n" +
                       (with_greedy ? "  - {name: greedy}\n" : ""));
}

nlohmann::json experimentStatus(const fs::path& out_dir) {
  auto [rc, out] = runAuvlab("experiment " + out_dir.string() + " --status --json");
  return rc == 0 ? nlohmann::json::parse(out) : nlohmann::json();
}

int doneCells(const fs::path& out_dir) {
  const auto s = experimentStatus(out_dir);
  return s.is_null() ? -1 : s["counts"]["done"].get<int>();
}

nlohmann::json submissions(const fs::path& out_dir) {
  return nlohmann::json::parse(readFile((out_dir / "slurm" / "submissions.json").string()));
}

/// Every cell's episodes.csv byte for byte, and its cell.json and summary.json files without timings.
void expectSameCellFiles(const fs::path& a, const fs::path& b) {
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a / "cells")) {
    const std::string name = e.path().filename().string();
    const fs::path rel = fs::relative(e.path(), a);
    if (name == "episodes.csv") {
      EXPECT_EQ(readFile(e.path().string()), readFile((b / rel).string())) << rel;
    } else if (name == "cell.json" || name == "summary.json") {
      ASSERT_TRUE(fs::exists(b / rel)) << rel;
      EXPECT_EQ(withoutTimings(nlohmann::json::parse(readFile(e.path().string()))),
                withoutTimings(nlohmann::json::parse(readFile((b / rel).string()))))
          << rel;
    } else {
      continue;
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

std::string shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}
}  // namespace

TEST(SlurmBackend, AJobArrayWritesTheFilesOfTheLocalBackendAndResubmittingSkipsWhatIsQueued) {
  ASSERT_NE(std::getenv("SLURM_CONF"), nullptr) << "run through ctest (fixture slurm_cluster)";
  const fs::path dir = tempDir("slurm-grid");
  const std::string file = experimentFile(dir, "[1, 2]", 6, true);
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + (dir / "local").string() + " --quiet");
  ASSERT_EQ(rc, 0) << out;

  const fs::path s = dir / "slurm";
  const std::string submit =
      "experiment " + file + " --out " + s.string() + " --backend slurm --max-parallel 2";
  std::tie(rc, out) = runAuvlab(submit);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("(4 tasks)"), std::string::npos) << out;
  // Submitted again while its tasks are queued or running: nothing new is submitted.
  std::tie(rc, out) = runAuvlab(submit);
  ASSERT_EQ(rc, 0) << out;
  if (doneCells(s) == 0) {
    EXPECT_NE(out.find("4 queued or running in Slurm, 0 to submit"), std::string::npos) << out;
  }
  EXPECT_EQ(submissions(s).size(), 1u);

  ASSERT_TRUE(waitUntil([&] { return doneCells(s) == 4; }, 300)) << experimentStatus(s).dump(2);
  ASSERT_TRUE(waitUntil([&] { return fs::exists(s / "report" / "report.md"); }, 120))
      << "the report job (afterany) did not run: " << shell("squeue; ls " + (s / "slurm" / "logs").string());
  expectSameCellFiles(dir / "local", s);
  const std::string script = readFile(submissions(s)[0]["array_script"].get<std::string>());
  EXPECT_NE(script.find("#SBATCH --array=0-3%2"), std::string::npos) << script;

  std::tie(rc, out) = runAuvlab(submit);  // all done: nothing to submit
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("4 done, 0 queued or running in Slurm, 0 to submit"), std::string::npos) << out;
  EXPECT_EQ(submissions(s).size(), 1u);
  fs::remove_all(dir);
}

TEST(SlurmBackend, ARequeuedTaskCheckpointsStartsAgainAndEndsWithTheFilesOfAnUninterruptedRun) {
  ASSERT_NE(std::getenv("SLURM_CONF"), nullptr) << "run through ctest (fixture slurm_cluster)";
  const fs::path dir = tempDir("slurm-requeue");
  const std::string file = experimentFile(dir, "[5]", 60, false);
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + (dir / "local").string() + " --quiet");
  ASSERT_EQ(rc, 0) << out;

  const fs::path s = dir / "slurm";
  std::tie(rc, out) = runAuvlab("experiment " + file + " --out " + s.string() + " --backend slurm");
  ASSERT_EQ(rc, 0) << out;
  const std::string task = submissions(s)[0]["array_job"].get<std::string>() + "_0";
  const fs::path train = s / "cells" / "s18" / "dhea_mecd" / "seed-5" / "train";
  ASSERT_TRUE(waitUntil([&] { return csvRows(train / "episodes.csv") >= 6; }, 300)) << shell("squeue");
  shell("scontrol requeue " + task);
  // Slurm holds a requeued job back (BeginTime, about two minutes); let it start as soon as it is pending.
  waitUntil([&] { return shell("squeue -h -r -j " + task + " -o %T").find("PENDING") != std::string::npos; },
            60);
  shell("scontrol update JobId=" + task + " StartTime=now");
  ASSERT_TRUE(waitUntil([&] { return doneCells(s) == 1; }, 300))
      << experimentStatus(s).dump(2) << shell("squeue");

  const std::string log = readFile((train.parent_path() / "log.txt").string());
  const auto stopped = log.find("training stopped by a signal after episode ");
  ASSERT_NE(stopped, std::string::npos) << "the task was not interrupted while it trained:\n" << log;
  EXPECT_LT(std::stoi(log.substr(stopped + 43)), 60) << log;
  EXPECT_NE(log.find("resuming " + train.string() + " from checkpoint"), std::string::npos) << log;
  expectSameCellFiles(dir / "local", s);
  fs::remove_all(dir);
}
