// The command line as users call it: exit codes, error messages with FILE:LINE:COL, run directory
// contents, byte-identical episodes.csv for the same seed, and resume.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "test_support.h"

using namespace auvlab::test;

namespace {
struct Result {
  int code;
  std::string output;
};
Result run(const std::string& args) {
  auto [code, output] = runAuvlab(args);
  return {code, output};
}
}  // namespace

TEST(Cli, ValidateAcceptsShippedScenes) {
  const Result r =
      run("validate " + sourcePath("scenes/default.yaml") + " " + sourcePath("scenes/tracking_9d.yaml"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("ok"), std::string::npos);
}

TEST(Cli, ValidateStatesWhichSeabedQueryTheSceneGets) {
  const std::string scene = sourcePath("scenes/tracking_9d.yaml");
  const Result field = run("validate " + scene);
  ASSERT_EQ(field.code, 0) << field.output;
  EXPECT_NE(field.output.find(scene + ": seabed query: height field of 180 x 180 cells"), std::string::npos)
      << field.output;
  // A loaded mesh that is no longer on an x-y grid (the same seabed turned about z) keeps FCL's tiles.
  const Result mesh = run("validate " + scene + " --set seabed.pose.rpy_deg=[0,0,30]");
  ASSERT_EQ(mesh.code, 0) << mesh.output;
  EXPECT_NE(mesh.output.find(scene + ": seabed query: whole mesh, "), std::string::npos) << mesh.output;
  EXPECT_NE(mesh.output.find("not a height field: vertices not on a regular x-y grid"), std::string::npos)
      << mesh.output;
}

TEST(Cli, ValidateRejectsBadFileWithLocationAndExitTwo) {
  const auto dir = tempDir("cli-bad");
  const std::string f =
      writeFile(dir / "bad.yaml", "workspace:\n  min: [0, 0, 0]\n  max: [1, 1, 1]\n  maxx: 3\n");
  const Result r = run("validate " + f);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(f + ":4:3: unknown key 'workspace.maxx'"), std::string::npos) << r.output;
}

TEST(Cli, RunWritesTheRunDirectoryDeterministically) {
  const auto dir = tempDir("cli-run");
  const std::string scene = sourcePath("scenes/tracking_18d.yaml");
  const Result a =
      run("run " + scene + " --agent greedy --episodes 3 --seed 7 --quiet --out " + (dir / "a").string());
  ASSERT_EQ(a.code, 0) << a.output;
  const Result b =
      run("run " + scene + " --agent greedy --episodes 3 --seed 7 --quiet --out " + (dir / "b").string());
  ASSERT_EQ(b.code, 0) << b.output;
  const std::string csv = readFile((dir / "a" / "episodes.csv").string());
  EXPECT_EQ(csv, readFile((dir / "b" / "episodes.csv").string()));
  EXPECT_EQ(csv.rfind("episode,return,steps,success,collision,out_of_bounds,targets_captured,path_length_m,"
                      "min_clearance_m",
                      0),
            0u);
  const auto summary = nlohmann::json::parse(readFile((dir / "a" / "summary.json").string()));
  for (const char* key : {"episodes", "success_rate", "collision_rate", "out_of_bounds_rate", "mean_return",
                          "mean_path_length_m", "env_steps_per_second"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_EQ(summary["episodes"], 3);
  const std::string config = readFile((dir / "a" / "config.yaml").string());
  EXPECT_NE(config.find("git_revision"), std::string::npos);
  // The binary's own revision, from the build: a 40-digit commit (this test runs in a git checkout).
  const auto at = config.find("git_revision: ");
  ASSERT_NE(at, std::string::npos) << config;
  const std::string revision = config.substr(at + 14, config.find('\n', at) - at - 14);
  EXPECT_TRUE(revision.size() >= 40 && revision.find_first_not_of("0123456789abcdef") >= 40) << revision;
  EXPECT_NE(config.find("seed: 7"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "a" / "trajectories" / "episode_00002.csv"));

  // A different seed gives different episodes.
  ASSERT_EQ(run("run " + scene + " --episodes 3 --seed 8 --quiet --out " + (dir / "c").string()).code, 0);
  EXPECT_NE(csv, readFile((dir / "c" / "episodes.csv").string()));
}

TEST(Cli, RunRefusesToClobberAndResumesExactly) {
  const auto dir = tempDir("cli-resume");
  const std::string scene = sourcePath("scenes/tracking_9d.yaml");
  const std::string out = (dir / "r").string();
  ASSERT_EQ(run("run " + scene + " --episodes 2 --seed 3 --quiet --no-trajectories --out " + out).code, 0);
  const std::string first = readFile(out + "/episodes.csv");
  const Result again = run("run " + scene + " --episodes 4 --seed 3 --quiet --out " + out);
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(readFile(out + "/episodes.csv"), first) << "a refused run must not touch the results";
  const Result wrong = run("run " + scene + " --episodes 4 --seed 4 --resume --quiet --out " + out);
  EXPECT_EQ(wrong.code, 2) << wrong.output;
  ASSERT_EQ(
      run("run " + scene + " --episodes 4 --seed 3 --resume --quiet --no-trajectories --out " + out).code, 0);
  const std::string whole = (dir / "w").string();
  ASSERT_EQ(run("run " + scene + " --episodes 4 --seed 3 --quiet --no-trajectories --out " + whole).code, 0);
  EXPECT_EQ(readFile(out + "/episodes.csv"), readFile(whole + "/episodes.csv"));
}

TEST(Cli, UnknownAgentAndSetErrorsExitTwo) {
  const auto dir = tempDir("cli-agent");
  const std::string scene = sourcePath("scenes/tracking_9d.yaml");
  Result r = run("run " + scene + " --agent nobody --episodes 1 --out " + (dir / "x").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown agent 'nobody'"), std::string::npos) << r.output;
  r = run("run " + scene + " --set auv.mass_kg=-3 --episodes 1 --out " + (dir / "y").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--set auv.mass_kg=-3"), std::string::npos) << r.output;
}

TEST(Cli, SceneReferenceInDocsIsCurrent) {
  // docs/scene-reference.md is generated by `auvlab schema`; regenerate it when a field changes.
  const Result r = run("schema");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(r.output, readFile(sourcePath("docs/scene-reference.md")))
      << "run: build/bin/auvlab schema > docs/scene-reference.md";
}
