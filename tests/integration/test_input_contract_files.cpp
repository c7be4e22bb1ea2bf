// The input contract, second part (issue 39): what a job writes stays inside its run directory and
// survives a failed write, and the command line refuses what it would otherwise take silently. One test
// per class of input; each drives the built `auvlab` as a user would.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
const std::string kScene = sourcePath("scenes/small_open.yaml");

std::string greedyRun(const fs::path& out, int episodes, const std::string& extra = "") {
  return "run " + kScene + " --agent greedy --episodes " + std::to_string(episodes) +
         " --seed 3 --quiet --out " + out.string() + " " + extra;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// `args` run inside a private mount namespace whose `dir` is a fresh tmpfs of `kib` KiB (a full disk
/// at the size chosen), the result copied to `keep` before the tmpfs goes; returns the exit code and
/// the output. `unshare -rm` needs no privilege where user namespaces are allowed.
std::pair<int, std::string> runOnSmallDisk(const fs::path& dir, int kib, const std::string& args,
                                           const fs::path& keep, const fs::path& seed = {}) {
  fs::create_directories(dir);
  // `seed`: a folder copied onto the disk first (what the command reads).
  const std::string fill = seed.empty() ? "" : "cp -a " + seed.string() + "/. " + dir.string() + "/ && ";
  const std::string script = "mount -t tmpfs -o size=" + std::to_string(kib) + "k none " + dir.string() +
                             " && " + fill + binaryPath("bin/auvlab") + " " + args + "; rc=$?; cp -a " +
                             dir.string() + "/. " + keep.string() + "/; exit $rc";
  fs::create_directories(keep);
  FILE* p = popen(("unshare -rm sh -c '" + script + "' 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  return {WEXITSTATUS(pclose(p)), out};
}

/// Every row of a run's episodes.csv names a trajectory file that is complete: its line count is the
/// episode's steps plus the header (the rows are written after the file they point at).
void expectRowsPointAtCompleteTrajectories(const fs::path& run) {
  const auto episodes = csvColumn(run / "episodes.csv", "episode");
  const auto steps = csvColumn(run / "episodes.csv", "steps");
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "episode_%05d.csv", std::stoi(episodes[i]));
    const fs::path traj = run / "trajectories" / name;
    ASSERT_TRUE(fs::is_regular_file(traj)) << traj;
    EXPECT_EQ(csvRows(traj), std::stoi(steps[i])) << traj;
  }
}
}  // namespace

TEST(InputContract, NoFileOutsideTheRunDirectoryIsWrittenThroughALinkPlantedInIt) {
  const auto dir = tempDir("contract-links");
  const std::string precious = writeFile(dir / "precious.txt", "keep me\n");
  const fs::path elsewhere = dir / "elsewhere";
  fs::create_directories(elsewhere);
  struct Plant {
    const char* name;     // inside the run directory
    fs::path target;      // what the link points at
    int exit_code;        // what `auvlab run` must answer
    const char* message;  // part of its output ("" when it runs)
  };
  const Plant plants[] = {
      {".lock", precious, 2, "is a symbolic link"},
      {"trajectories/episode_00000.csv", precious, 0, ""},
      {"trajectories", elsewhere, 2, "is a symbolic link"},
      {"summary.json", precious, 0, ""},
      {"config.yaml", precious, 0, ""},
  };
  for (const auto& p : plants) {
    const fs::path run = dir / (std::string("run-") + std::to_string(&p - plants));
    fs::create_directories((run / p.name).parent_path());
    fs::create_symlink(p.target, run / p.name);
    const auto [code, output] = runAuvlab(greedyRun(run, 2));
    EXPECT_EQ(code, p.exit_code) << p.name << ": " << output;
    EXPECT_TRUE(contains(output, p.message)) << p.name << ": " << output;
    EXPECT_FALSE(contains(output, "internal error")) << output;
    EXPECT_EQ(readFile(precious), "keep me\n") << p.name << ": the link's target was written";
    EXPECT_TRUE(fs::is_empty(elsewhere)) << p.name << ": a file was made outside the run directory";
    if (code == 0) {
      EXPECT_FALSE(fs::is_symlink(run / p.name)) << p.name << ": the job's own file replaces the link";
    }
  }
  // A training run's checkpoints folder: the same.
  const fs::path train = dir / "train";
  fs::create_directories(train);
  fs::create_symlink(elsewhere, train / "checkpoints");
  const auto [code, output] = runAuvlab("train " + sourcePath("scenes/learning_basic.yaml") +
                                        " --agent dqn --episodes 1 --quiet --out " + train.string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, (train / "checkpoints").string() + ": is a symbolic link")) << output;
  EXPECT_TRUE(fs::is_empty(elsewhere));
}

TEST(InputContract, AFullDiskStopsARunAtItsLastCompleteEpisodeAndResumeFinishesItExactly) {
  const auto dir = tempDir("contract-full-run");
  const fs::path whole = dir / "whole";
  ASSERT_EQ(runAuvlab(greedyRun(whole, 6)).first, 0);
  // A disk that holds a few episodes' trajectories, not six.
  const fs::path mnt = dir / "mnt", kept = dir / "kept";
  const auto [code, output] = runOnSmallDisk(mnt, 32, greedyRun(mnt / "r", 6), kept);
  ASSERT_FALSE(contains(output, "mount:"))
      << "this test needs a tmpfs in a private mount namespace: " << output;
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "No space left on device")) << output;
  EXPECT_FALSE(contains(output, "internal error")) << output;
  const int rows = csvRows(kept / "r" / "episodes.csv");
  EXPECT_LT(rows, 6) << "the disk was meant to fill before the end";
  expectRowsPointAtCompleteTrajectories(kept / "r");
  // Continued where there is room: the same rows and trajectories as the run that never stopped.
  const auto [resumed, resume_output] = runAuvlab(greedyRun(kept / "r", 6, "--resume"));
  ASSERT_EQ(resumed, 0) << resume_output;
  EXPECT_EQ(readFile((kept / "r" / "episodes.csv").string()), readFile((whole / "episodes.csv").string()));
  for (const auto& f : fs::directory_iterator(whole / "trajectories"))
    EXPECT_EQ(readFile((kept / "r" / "trajectories" / f.path().filename()).string()),
              readFile(f.path().string()))
        << f.path().filename();
}

TEST(InputContract, AFullDiskAtACheckpointIsAClearErrorAndTheLatestCheckpointStaysWhole) {
  const auto dir = tempDir("contract-full-ckpt");
  const fs::path mnt = dir / "mnt", kept = dir / "kept";
  // Room for the rows and config, not for a DQN checkpoint (its networks and replay are larger).
  const auto [code, output] = runOnSmallDisk(
      mnt, 96,
      "train " + sourcePath("scenes/learning_basic.yaml") +
          " --agent dqn --episodes 2 --checkpoint-every 1 --quiet --out " + (mnt / "t").string(),
      kept);
  ASSERT_FALSE(contains(output, "mount:")) << output;
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "cannot write the checkpoint")) << output;
  EXPECT_TRUE(contains(output, "No space left on device")) << output;
  EXPECT_FALSE(contains(output, "internal error")) << output;
  // Whatever `latest` names is a complete checkpoint; no temporary folder is taken for one.
  const std::string latest = readFile((kept / "t" / "checkpoints" / "latest").string());
  if (!latest.empty()) {
    EXPECT_TRUE(fs::exists(kept / "t" / "checkpoints" / latest / "manifest.json"));
  }
}

TEST(InputContract, AFullDiskWhileTheReportIsWrittenLeavesThePreviousReport) {
  const auto dir = tempDir("contract-full-report");
  const std::string exp =
      writeFile(dir / "e.yaml", "name: e\nseeds: [1]\neval_episodes: 2\nscenes:\n  - {file: " + kScene +
                                    ", set: {episode.max_steps: 60}}\nagents:\n"
                                    "  - {name: greedy}\n");
  const fs::path grid = dir / "grid";
  ASSERT_EQ(runAuvlab("experiment " + exp + " --out " + grid.string() + " --quiet").first, 0);
  ASSERT_EQ(runAuvlab("report " + grid.string()).first, 0);
  const std::string before = readFile((grid / "report" / "report.md").string());
  // The grid and its report on a disk with room for them and 96 KiB more: a second report does not fit.
  std::uintmax_t bytes = 0;
  for (const auto& f : fs::recursive_directory_iterator(grid))
    if (f.is_regular_file()) bytes += (f.file_size() + 4095) / 4096 * 4096;
  const fs::path mnt = dir / "mnt", kept = dir / "kept";
  const auto [code, output] =
      runOnSmallDisk(mnt, static_cast<int>(bytes / 1024) + 96, "report " + mnt.string(), kept, grid);
  ASSERT_FALSE(contains(output, "mount:")) << output;
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "cannot write the report: No space left on device")) << output;
  EXPECT_FALSE(contains(output, "Traceback")) << output;
  EXPECT_EQ(readFile((kept / "report" / "report.md").string()), before) << "the previous report was changed";
  for (const auto& f : fs::directory_iterator(kept))
    EXPECT_NE(f.path().filename().string().rfind(".report-new-", 0), 0u) << "a half-written report was left";
}

TEST(InputContract, OverwriteLeavesNothingOfThePreviousRun) {
  const auto dir = tempDir("contract-overwrite");
  const fs::path run = dir / "r";
  ASSERT_EQ(runAuvlab(greedyRun(run, 4)).first, 0);
  ASSERT_TRUE(fs::exists(run / "trajectories" / "episode_00003.csv"));
  const auto [code, output] = runAuvlab(greedyRun(run, 2, "--overwrite"));
  ASSERT_EQ(code, 0) << output;
  EXPECT_EQ(csvRows(run / "episodes.csv"), 2);
  EXPECT_FALSE(fs::exists(run / "trajectories" / "episode_00003.csv"))
      << "a trajectory of the old run was kept";
  expectRowsPointAtCompleteTrajectories(run);
  // A training's directory is not a run's to overwrite: its rows and checkpoints stay.
  const fs::path train = dir / "t";
  ASSERT_EQ(runAuvlab("train " + sourcePath("scenes/learning_basic.yaml") +
                      " --agent dqn --episodes 1 --quiet --out " + train.string())
                .first,
            0);
  const auto [refused, said] = runAuvlab(greedyRun(train, 1, "--overwrite"));
  EXPECT_EQ(refused, 2) << said;
  EXPECT_TRUE(contains(said, "holds a train job's results")) << said;
  EXPECT_EQ(csvRows(train / "episodes.csv"), 1);
}

TEST(InputContract, CheckpointPruningRemovesOnlyItsOwnCheckpoints) {
  const auto dir = tempDir("contract-prune");
  const fs::path run = dir / "t";
  const std::string train = "train " + sourcePath("scenes/learning_basic.yaml") +
                            " --agent dqn --checkpoint-every 1 --keep-checkpoints 1 --quiet --out " +
                            run.string();
  ASSERT_EQ(runAuvlab(train + " --episodes 1").first, 0);
  // A user's folders beside the checkpoints, one of which sorts after every ckpt-NNNNNN by name.
  for (const char* foreign : {"ckpt-zzz", "ckpt-000001.bak", "notes"})
    fs::create_directories(run / "checkpoints" / foreign);
  const auto [code, output] = runAuvlab(train + " --episodes 3 --resume");
  ASSERT_EQ(code, 0) << output;
  const std::string latest = readFile((run / "checkpoints" / "latest").string());
  EXPECT_EQ(latest, "ckpt-000003");
  EXPECT_TRUE(fs::exists(run / "checkpoints" / latest / "manifest.json")) << "latest names a removed folder";
  EXPECT_FALSE(fs::exists(run / "checkpoints" / "ckpt-000002")) << "an old checkpoint was kept";
  for (const char* foreign : {"ckpt-zzz", "ckpt-000001.bak", "notes"})
    EXPECT_TRUE(fs::exists(run / "checkpoints" / foreign)) << foreign << " was removed";
}

TEST(InputContract, ACheckpointActsOnlyAsTheAgentAndObservationItWasTrainedOn) {
  const auto dir = tempDir("contract-ckpt-agent");
  const fs::path train = dir / "t";
  ASSERT_EQ(runAuvlab("train " + sourcePath("scenes/learning_basic.yaml") +
                      " --agent dqn --episodes 1 --quiet --out " + train.string())
                .first,
            0);
  const std::string ckpt = (train / "checkpoints").string();
  // Another agent named for it: refused, naming the agent that trained it.
  auto [code, output] =
      runAuvlab("run " + sourcePath("scenes/learning_basic.yaml") + " --agent mpdqn --checkpoint " + ckpt +
                " --episodes 1 --quiet --out " + (dir / "a").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "trained by agent 'dqn'")) << output;
  // No --agent: the checkpoint's own, whatever the scene names.
  std::tie(code, output) = runAuvlab("run " + sourcePath("scenes/learning_basic.yaml") + " --checkpoint " +
                                     ckpt + " --episodes 1 --quiet --out " + (dir / "b").string());
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(contains(readFile((dir / "b" / "config.yaml").string()), "agent: dqn"));
  // Another observation preset: refused, naming both sizes.
  std::tie(code, output) = runAuvlab("run " + sourcePath("scenes/tracking_36d.yaml") + " --checkpoint " +
                                     ckpt + " --episodes 1 --quiet --out " + (dir / "c").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "36-feature preset")) << output;
  EXPECT_FALSE(fs::exists(dir / "c" / "episodes.csv"));
  // A learner with no checkpoint acts, warned that it is untrained.
  std::tie(code, output) = runAuvlab("run " + sourcePath("scenes/learning_basic.yaml") +
                                     " --agent dqn --episodes 1 --out " + (dir / "d").string());
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(contains(output, "untrained")) << output;
}

TEST(InputContract, ValuesTheCommandLineWouldTakeSilentlyAreRefused) {
  const auto dir = tempDir("contract-cli");
  const std::string out = " --out " + (dir / "x").string();
  struct Case {
    std::string args;
    const char* message;
  };
  const Case cases[] = {
      {"run " + kScene + " --seed -1" + out, "a seed is a whole number"},
      {"run " + kScene + " --seed 18446744073709551616" + out, "a seed is a whole number"},
      {"train " + kScene + " --agent dqn --seed 1e3" + out, "a seed is a whole number"},
      {"run " + kScene + " --resume --overwrite" + out, "excludes"},
      {"train " + kScene + " --agent dqn --checkpoint-every 0" + out, "--checkpoint-every"},
      {"run " + kScene + " --set include=" + kScene + out, "'include' cannot be overridden"},
      {"plan " + kScene + " --start=0,0,-20 --goal=0,0,5000" + out,
       "--goal 0,0,5000 is outside the workspace"},
      {"plan " + kScene + " --start=0,0,-20 --goal=0,10,-20 --time -1" + out, "above 0"},
      {"plan " + kScene + " --start=0,0,-20 --goal=nan,0,-20" + out, "must be X,Y,Z"},
      {"bench-planners " + kScene + " --runs 0" + out, "--runs"},
      {"experiment " + sourcePath("experiments/demo.yaml") + " --jobs 0" + out, "--jobs"},
      {"experiment " + sourcePath("experiments/demo.yaml") + " --cell ''" + out, "names no cell"},
      {"run " + kScene + " --set 'workspace.max=[1e155, 1e155, 1e155]'" + out, "workspace.max"},
  };
  for (const auto& c : cases) {
    const auto [code, output] = runAuvlab(c.args);
    EXPECT_EQ(code, 2) << c.args << ": " << output;
    EXPECT_TRUE(contains(output, c.message)) << c.args << ": " << output;
    EXPECT_FALSE(fs::exists(dir / "x" / "episodes.csv")) << c.args;
  }
  const auto [code, output] = runAuvlab("--version");
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(contains(output, "auvlab ") && contains(output, "plugin ABI tag")) << output;
}

TEST(InputContract, ResumeWithOtherOptionsNamesWhatDiffers) {
  const auto dir = tempDir("contract-resume");
  const fs::path run = dir / "r";
  ASSERT_EQ(runAuvlab(greedyRun(run, 1)).first, 0);
  const auto [code, output] = runAuvlab(
      "run " + kScene + " --agent random --episodes 2 --seed 4 --resume --quiet --out " + run.string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "run.agent (was 'greedy', now 'random')")) << output;
  EXPECT_TRUE(contains(output, "run.seed (was '3', now '4')")) << output;
}

TEST(InputContract, LimitsAreTheAnswerToUnboundedIncludesAndSpecialFiles) {
  const auto dir = tempDir("contract-limits");
  // A chain of 10,000 includes without a cycle: refused at the limit, not a stack overflow.
  const int n = 10000;
  for (int i = 0; i < n; ++i)
    writeFile(dir / ("c" + std::to_string(i) + ".yaml"),
              i + 1 < n ? "include: c" + std::to_string(i + 1) + ".yaml\n" : "name: end\n");
  auto [code, output] = runAuvlab("validate " + (dir / "c0.yaml").string());
  EXPECT_EQ(code, 2) << output.substr(0, 400);
  EXPECT_TRUE(contains(output, "includes nest more than 64 deep")) << output.substr(0, 400);
  // A mesh path that is a named pipe: refused at once (a reader would wait for a writer forever).
  const fs::path fifo = dir / "rock.obj";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const std::string scene =
      writeFile(dir / "scene.yaml", "include: " + kScene +
                                        "\nobstacles:\n  - {name: rock, type: mesh, mesh: " + fifo.string() +
                                        ", pose: {position: [0, 30, -20]}}\n");
  std::tie(code, output) = runAuvlab("validate " + scene);
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "is not a regular file")) << output;
}

TEST(InputContract, ValidateWarnsOfAStartInsideAnObstacleAndAnObstacleOutsideTheWorkspace) {
  const auto dir = tempDir("contract-warn");
  // A closed cube mesh (12 triangles) around the start, and a box far outside the workspace.
  const std::string cube =
      writeFile(dir / "cube.obj",
                "v -5 -5 -5\nv 5 -5 -5\nv 5 5 -5\nv -5 5 -5\nv -5 -5 5\nv 5 -5 5\nv 5 5 5\n"
                "v -5 5 5\nf 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\n"
                "f 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  const std::string scene = writeFile(
      dir / "scene.yaml",
      "include: " + sourcePath("scenes/tracking_9d.yaml") +
          "\nauv: {start: {position: [0, 0, -30]}}\nobstacles:\n  - {name: shell, type: mesh, mesh: " + cube +
          ", pose: {position: [0, 0, -30]}}\n  - {name: far, type: box, size: [2, 2, 2], pose: {position: "
          "[0, 0, 900]}}\n");
  const auto [code, output] = runAuvlab("validate " + scene);
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(contains(output, "is inside obstacle 'shell' (a closed mesh)")) << output;
  EXPECT_TRUE(contains(output, "obstacle 'far'")) << output;
  EXPECT_TRUE(contains(output, "outside the workspace")) << output;
  // The shipped scenes have neither.
  const auto [shipped_code, shipped] = runAuvlab("validate " + sourcePath("scenes/tracking_dense.yaml"));
  EXPECT_EQ(shipped_code, 0) << shipped;
  EXPECT_FALSE(contains(shipped, "warning")) << shipped;
}
