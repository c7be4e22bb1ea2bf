// The Slurm backend of `auvlab experiment` against a real Slurm: the single-node cluster that
// scripts/slurm-local.sh starts for this suite (ctest fixture slurm_cluster, SLURM_CONF set by ctest).
// A grid submitted as a job array writes the same files as the local backend; a task requeued while
// it trains checkpoints, starts again and ends with the files of an uninterrupted run; resubmitting
// submits only what is neither done nor queued; every string of a user's reaches sbatch's #SBATCH
// parser and bash as one value, or is refused; a grid past the cluster's largest array is split.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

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

/// `text` quoted for sh.
std::string q(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// The arguments sbatch's #SBATCH parser reads from `script`, in order, as `sbatch --test-only -vvv`
/// reports them ("Found in script, argument ..."); a test failure when sbatch refuses the script.
std::vector<std::string> sbatchArguments(const std::string& script) {
  const std::string out = shell("sbatch --test-only -vvv " + q(script) + " 2>&1 && echo SBATCH-ACCEPTED");
  std::vector<std::string> args;
  const std::string mark = "Found in script, argument \"";
  std::stringstream lines(out);
  for (std::string line; std::getline(lines, line);)
    if (const auto at = line.find(mark); at != std::string::npos)
      args.push_back(line.substr(at + mark.size(), line.size() - at - mark.size() - 1));
  if (out.find("SBATCH-ACCEPTED") == std::string::npos)
    ADD_FAILURE() << "sbatch refused " << script << ":\n" << out;
  return args;
}

/// The lines of `script` that bash runs (neither comments nor blank), after `bash -n` has parsed it.
std::vector<std::string> shellLines(const std::string& script) {
  EXPECT_EQ(shell("bash -n " + q(script) + " 2>&1 && echo PARSED"), "PARSED\n") << script;
  std::vector<std::string> lines;
  std::stringstream text(readFile(script));
  for (std::string line; std::getline(text, line);)
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  return lines;
}

/// Whether Slurm still lists the job (any of its array tasks).
bool queued(const std::string& job) {
  std::stringstream lines(shell("squeue -h -o %F"));
  for (std::string line; std::getline(lines, line);)
    if (line == job) return true;
  return false;
}

/// A one-cell grid (greedy, one short evaluation episode) whose name holds what a script must not run.
std::string hostileGrid(const fs::path& dir) {
  return writeFile(
      dir / "grid.yaml",
      "name: \"x y #SBATCH --partition=evil\\n$(touch INJECTED)\"\nseeds: [1]\neval_episodes: 1\n"
      "scenes:\n  - {file: " +
          sourcePath("scenes/learning_basic.yaml") +
          ", label: s18, set: {episode.max_steps: 20}}\nagents:\n  - {name: greedy}\n");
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

// Every string of a user's in a batch script is one value to sbatch's #SBATCH parser and to bash, or is
// refused: --out directories with spaces and sbatch options, shell syntax and quotes, Slurm's own '%'
// and `hetjob`, and --slurm-arg values holding the same. Each grid is submitted for real: sbatch's
// parser reads exactly the intended options, bash runs exactly the intended lines, the task writes its
// log where --output says and runs its cell, and nothing injected runs.
TEST(SlurmBackend, AnOutDirectoryOrSlurmArgHoldingSpacesQuotesShellOrSlurmSyntaxIsOneValueForSbatchAndBash) {
  ASSERT_NE(std::getenv("SLURM_CONF"), nullptr) << "run through ctest (fixture slurm_cluster)";
  const fs::path dir = tempDir("slurm-hostile");
  const std::string file = hostileGrid(dir);
  const std::string comment = "--comment=a b # c \"d\" 'e' \\ hetjob $(touch INJECTED) %x";
  std::vector<fs::path> outs;
  for (const char* name : {"o --partition=evil --comment=#", "q'u\"o$(touch INJECTED)`touch INJECTED`;#",
                           "p%x %A hetjob \xc3\xbc"}) {
    const fs::path out = dir / name;
    auto [rc, said] = runAuvlab("experiment " + file + " --out " + q(out.string()) +
                                " --backend slurm --slurm-arg=" + q(comment) + " --slurm-arg=-pmain");
    ASSERT_EQ(rc, 0) << said;
    outs.push_back(out);
    const auto record = submissions(out)[0];
    std::string logs;
    for (const char ch : (out / "slurm" / "logs").string())
      logs += ch == '%' ? std::string("%%") : std::string(1, ch);
    const std::vector<std::string> tail{comment, "-pmain"};
    std::vector<std::string> array{"--job-name=auvlab-x_y__SBATCH_--partition_evil___touch_INJECTED_",
                                   "--array=0-0",
                                   "--output=" + logs + "/%A_%a.out",
                                   "--open-mode=append",
                                   "--cpus-per-task=1",
                                   "--signal=B:TERM@120",
                                   "--requeue"};
    array.insert(array.end(), tail.begin(), tail.end());
    EXPECT_EQ(sbatchArguments(record["array_script"]), array);
    std::vector<std::string> report{"--job-name=auvlab-x_y__SBATCH_--partition_evil___touch_INJECTED_-report",
                                    "--output=" + logs + "/report-%j.out", "--cpus-per-task=1"};
    report.insert(report.end(), tail.begin(), tail.end());
    EXPECT_EQ(sbatchArguments(record["report_script"]), report);

    const auto lines = shellLines(record["array_script"]);
    ASSERT_EQ(lines.size(), 7u) << readFile(record["array_script"]);
    EXPECT_EQ(lines[0], "set -euo pipefail");
    EXPECT_EQ(lines[1].rfind("export AUVLAB_PLUGIN_PATH='", 0), 0u);
    EXPECT_EQ(lines[3], "cells=(");
    EXPECT_EQ(lines[4], "  's18/greedy/seed-1'");
    EXPECT_EQ(lines[5], ")");
    EXPECT_EQ(lines[6].rfind("exec '", 0), 0u);
    EXPECT_EQ(shellLines(record["report_script"]).size(), 2u);
  }
  // The tasks ran their cells, logged where --output says, and the report job ran after them.
  for (const auto& out : outs) {
    const std::string job = submissions(out)[0]["array_job"];
    EXPECT_TRUE(waitUntil([&] { return fs::exists(out / "cells/s18/greedy/seed-1/cell.json"); }, 120))
        << out << shell("squeue");
    EXPECT_TRUE(waitUntil([&] { return fs::exists(out / "slurm" / "logs" / (job + "_0.out")); }, 30)) << out;
    const std::string report_job = submissions(out)[0]["report_job"];
    EXPECT_TRUE(waitUntil(
        [&] { return fs::exists(out / "slurm" / "logs" / ("report-" + report_job + ".out")); }, 120))
        << out;
    EXPECT_TRUE(waitUntil([&] { return !queued(report_job); }, 120)) << shell("squeue");
    EXPECT_TRUE(fs::exists(out / "report" / "report.md"))
        << readFile((out / "slurm" / "logs" / ("report-" + report_job + ".out")).string());
  }
  for (const fs::path& where : {fs::current_path(), dir})
    for (const auto& e :
         fs::recursive_directory_iterator(where, fs::directory_options::skip_permission_denied))
      EXPECT_NE(e.path().filename(), "INJECTED") << e.path();
  fs::remove_all(dir);
}

// What no quoting carries into a batch script is refused before anything is written, exit 2 naming the
// option: a control character (a newline would start a shell line; sbatch refuses a CR) in --out or a
// --slurm-arg, a backslash in --out (it turns Slurm's %A_%a file name patterns off), a --slurm-arg that
// is not one option, and labels that are not names.
TEST(SlurmBackend, WhatNoQuotingCarriesIntoABatchScriptIsRefusedNamingTheOption) {
  const fs::path dir = tempDir("slurm-refused");
  const std::string file = hostileGrid(dir);
  const auto refused = [&](const std::string& out, const std::string& args, const std::string& named) {
    auto [rc, said] =
        runAuvlab("experiment " + file + " --out " + q((dir / out).string()) + " --backend slurm " + args);
    EXPECT_EQ(rc, 2) << said;
    EXPECT_NE(said.find(named), std::string::npos) << said;
    EXPECT_FALSE(fs::exists(dir / out)) << "a refused submission wrote " << out;
  };
  refused("nl\ntouch INJECTED;#", "", "--out '");
  refused("cr\rx", "", "control character");
  refused("tab\tx", "--dry-run", "--out '");
  refused("back\\slash", "", "holds a backslash");
  refused("o", "--slurm-arg=" + q("--comment=a\n#SBATCH --partition=evil"),
          "--slurm-arg '--comment=a\\n#SBATCH");
  refused("o", "--slurm-arg=" + q("--partition main"), "--slurm-arg '--partition main'");
  refused("o", "--slurm-arg=" + q("#SBATCH --partition=evil"), "give one sbatch option per --slurm-arg");
  const std::string bad_label = writeFile(
      dir / "label.yaml", "seeds: [1]\nscenes:\n  - {file: " + sourcePath("scenes/learning_basic.yaml") +
                              ", label: \"s $(touch INJECTED)\"}\nagents:\n  - {name: greedy}\n");
  auto [rc, said] =
      runAuvlab("experiment " + bad_label + " --out " + (dir / "l").string() + " --backend slurm");
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find("label 's $(touch INJECTED)' is not 1 to 100"), std::string::npos) << said;
  EXPECT_FALSE(fs::exists(dir / "l"));
  fs::remove_all(dir);
}

// Slurm refuses an array past MaxArraySize (`scontrol show config`; 1001 here, Slurm's default): a grid
// of more cells is submitted as several arrays, each of at most that many tasks, chained (afterany) when
// --max-parallel is given so that it still bounds the tasks running at once, and one report job after
// all of them. Held (--hold), so that none of the 1002 tasks runs.
TEST(SlurmBackend, AGridPastTheClustersLargestArrayIsSubmittedAsSeveralArraysAndOneReport) {
  ASSERT_NE(std::getenv("SLURM_CONF"), nullptr) << "run through ctest (fixture slurm_cluster)";
  ASSERT_NE(shell("scontrol show config").find("MaxArraySize            = 1001"), std::string::npos);
  const fs::path dir = tempDir("slurm-split");
  std::string seeds;
  for (int i = 1; i <= 1002; ++i) seeds += (i > 1 ? ", " : "") + std::to_string(i);
  const std::string file = writeFile(dir / "grid.yaml", "name: big\nseeds: [" + seeds +
                                                            "]\neval_episodes: 1\nscenes:\n  - {file: " +
                                                            sourcePath("scenes/learning_basic.yaml") +
                                                            ", label: s18}\nagents:\n  - {name: greedy}\n");
  const fs::path out = dir / "out";
  auto [rc, said] = runAuvlab("experiment " + file + " --out " + out.string() +
                              " --backend slurm --max-parallel 3 --slurm-arg=--hold");
  ASSERT_EQ(rc, 0) << said;
  const auto s = submissions(out);
  ASSERT_EQ(s.size(), 2u) << said;
  EXPECT_NE(
      said.find("1002 cells are more than one job array holds on this cluster (MaxArraySize 1001): 2 arrays"),
      std::string::npos)
      << said;
  EXPECT_NE(said.find(" (1001 tasks), "), std::string::npos) << said;
  EXPECT_EQ(s[0]["cells"].size(), 1001u);
  EXPECT_EQ(s[1]["cells"].size(), 1u);
  EXPECT_EQ(s[1]["cells"][0], "s18/greedy/seed-1002");
  EXPECT_EQ(s[0]["report_job"], s[1]["report_job"]);
  EXPECT_NE(readFile(s[0]["array_script"]).find("#SBATCH --array=0-1000%3\n"), std::string::npos);
  EXPECT_NE(readFile(s[1]["array_script"]).find("#SBATCH --array=0-0%3\n"), std::string::npos);
  const std::string first = s[0]["array_job"], second = s[1]["array_job"], report = s[0]["report_job"];
  // The second array waits for the first; the report for both.
  EXPECT_NE(shell("squeue -h -j " + second + " -o %E").find("afterany:" + first), std::string::npos);
  const std::string report_after = shell("squeue -h -j " + report + " -o %E");
  EXPECT_NE(report_after.find("afterany:" + first), std::string::npos) << report_after;
  EXPECT_NE(report_after.find("afterany:" + second), std::string::npos) << report_after;
  shell("scancel " + first + " " + second + " " + report);
  EXPECT_TRUE(waitUntil([&] { return !queued(first) && !queued(second) && !queued(report); }, 60));
  fs::remove_all(dir);
}
