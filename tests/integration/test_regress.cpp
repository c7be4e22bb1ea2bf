// Collision-regression suites (`auvlab regress`, issue 42): record a suite, check it against the record,
// catch a changed build of a plugin naming the case, the expectation, the episode and the step, and
// the replay command that reproduces the episode alone; paired rates that tell noise from a real
// increase; JUnit XML; bad suites refused with their location.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "auvlab/app/regress.h"
#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
const std::string kPlugins = AUVLAB_TEST_PLUGIN_DIR;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// A suite of two cases: the test plugin over the small scene's pillars (it keeps 1 m of clearance
/// there), and greedy pursuit under the supervisor on the dense field, each with limits and "same as
/// the record".
std::string writeSuite(const fs::path& dir) {
  return writeFile(dir / "suite.yaml",
                   "name: plugin-suite\n"
                   "cases:\n"
                   "  - name: pillars-steer\n"
                   "    scene: " +
                       sourcePath("scenes/small_open.yaml") +
                       "\n"
                       "    set: {episode.max_steps: 300}\n"
                       "    agent: {name: test_steer}\n"
                       "    seed: 4\n"
                       "    episodes: 4\n"
                       "    expect: {max_collisions: 0, min_clearance_m: 1, min_success_rate: 0.75, "
                       "max_path_length_m: 500,\n"
                       "             same_as_record: true}\n"
                       "  - name: dense-greedy-shielded\n"
                       "    scene: " +
                       sourcePath("scenes/tracking_dense.yaml") +
                       "\n"
                       "    set: {episode.max_steps: 200}\n"
                       "    agent: {name: greedy}\n"
                       "    supervisor: rrtconnect\n"
                       "    seed: 2\n"
                       "    episodes: 2\n"
                       "    expect: {max_collisions: 0, max_out_of_bounds: 0, same_as_record: true}\n");
}

std::string withPlugin(const std::string& variant, const std::string& args) {
  return "--plugin " + kPlugins + "/" + variant + "/libauvlab_plugin_test_steer.so " + args;
}
}  // namespace

TEST(Regress, ARecordedSuiteChecksCleanOnTheSameBuildAndWritesJUnit) {
  const auto dir = tempDir("regress-clean");
  const std::string suite = writeSuite(dir), record = (dir / "record").string();
  auto [code, output] =
      runAuvlab(withPlugin("steer", "regress " + suite + " --record " + record + " --jobs 2"));
  ASSERT_EQ(code, 0) << output;
  EXPECT_TRUE(fs::exists(dir / "record" / "record.json"));
  EXPECT_TRUE(fs::exists(dir / "record" / "cases" / "pillars-steer" / "trajectories" / "episode_00003.csv"));
  const std::string junit = (dir / "junit.xml").string();
  std::tie(code, output) = runAuvlab(
      withPlugin("steer", "regress " + suite + " --check " + record + " --jobs 2 --junit " + junit));
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(contains(output, "ok    pillars-steer")) << output;
  EXPECT_TRUE(contains(output, "regress: 2/2 case(s) hold")) << output;
  const std::string xml = readFile(junit);
  EXPECT_TRUE(contains(xml, "<testsuite name=\"plugin-suite\" tests=\"2\" failures=\"0\"")) << xml;
  const std::regex testcase("<testcase ");
  EXPECT_EQ(std::distance(std::sregex_iterator(xml.begin(), xml.end(), testcase), std::sregex_iterator()), 2);
  // The case names, for a build system's test list.
  std::tie(code, output) = runAuvlab(withPlugin("steer", "regress " + suite + " --list"));
  EXPECT_EQ(output, "pillars-steer\ndense-greedy-shielded\n");
}

TEST(Regress, AChangedBuildThatSteersCloserIsCaughtNamingTheCaseTheStepAndTheReplay) {
  const auto dir = tempDir("regress-closer");
  const std::string suite = writeSuite(dir), record = (dir / "record").string();
  ASSERT_EQ(runAuvlab(withPlugin("steer", "regress " + suite + " --record " + record)).first, 0);
  const std::string junit = (dir / "junit.xml").string();
  const auto [code, output] =
      runAuvlab(withPlugin("steer_closer", "regress " + suite + " --check " + record + " --junit " + junit));
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  EXPECT_TRUE(contains(output, "FAIL  pillars-steer")) << output;
  EXPECT_TRUE(contains(output, "ok    dense-greedy-shielded")) << "the other case still holds: " << output;
  EXPECT_TRUE(contains(output, "min_clearance_m 1: ")) << output;
  EXPECT_TRUE(contains(output, "min_success_rate 0.75: 0 (failed: episodes 0, 1, 2, 3)")) << output;
  EXPECT_FALSE(contains(output, "max_path_length_m")) << "a limit that holds is not a finding: " << output;
  EXPECT_TRUE(std::regex_search(output, std::regex("same_as_record: episode 0, step [0-9]+: [a-z_0-9]+ is ")))
      << output;
  EXPECT_TRUE(contains(output, "note: agent identity differs")) << "another build of the plugin: " << output;
  EXPECT_TRUE(contains(readFile(junit), "failures=\"1\"")) << readFile(junit);
  // The replay command printed for the divergence reruns that episode alone, as the check ran it.
  std::smatch m;
  const std::string text = output;
  ASSERT_TRUE(std::regex_search(
      text, m, std::regex("same_as_record: episode ([0-9]+)[^\n]*\n      replay: ([^\n]*) && ")))
      << output;
  const std::string episode = m[1], replay = m[2];
  const int replayed = std::system((replay + " > /dev/null 2>&1").c_str());
  ASSERT_EQ(replayed, 0) << replay;
  char name[64];
  std::snprintf(name, sizeof name, "episode_%05d.csv", std::stoi(episode));
  EXPECT_EQ(readFile((dir / "record.check" / "replay" / "pillars-steer" / "trajectories" / name).string()),
            readFile((dir / "record.check" / "cases" / "pillars-steer" / "trajectories" / name).string()));
}

TEST(Regress, APairedRateIncreaseIsARegressionOnlyWhenMcNemarSaysSo) {
  // Exact one-sided McNemar, by hand: n discordant pairs, P(X >= worse) for X ~ Bin(n, 1/2).
  EXPECT_DOUBLE_EQ(auvlab::mcnemarOneSided(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(auvlab::mcnemarOneSided(1, 0), 0.5);
  EXPECT_NEAR(auvlab::mcnemarOneSided(5, 0), 1.0 / 32, 1e-12);
  EXPECT_NEAR(auvlab::mcnemarOneSided(3, 1), 5.0 / 16, 1e-12);
  EXPECT_NEAR(auvlab::mcnemarOneSided(0, 4), 1.0, 1e-12);
  // Recorded with the test plugin on the dense field (it collides in some episodes), checked with the
  // same build (the same episodes: no change) and with the changed build that steers at obstacles
  // (collisions rise on the same episodes): only the second is a regression.
  const auto dir = tempDir("regress-paired");
  const std::string suite = writeFile(
      dir / "paired.yaml",
      "name: paired\ncases:\n  - name: dense\n    scene: " + sourcePath("scenes/tracking_dense.yaml") +
          "\n    set: {episode.max_steps: 300}\n    agent: {name: test_steer}\n"
          "    seed: 7\n    episodes: 16\n    expect: {max_collision_increase: 0.05}\n");
  const std::string record = (dir / "record").string();
  ASSERT_EQ(runAuvlab(withPlugin("steer", "regress " + suite + " --record " + record)).first, 0);
  auto [code, output] = runAuvlab(withPlugin("steer", "regress " + suite + " --check " + record));
  EXPECT_EQ(code, 0) << output;
  std::tie(code, output) = runAuvlab(withPlugin("steer_closer", "regress " + suite + " --check " + record));
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  EXPECT_TRUE(
      std::regex_search(output, std::regex("max_collision_increase 0.05: 0.[0-9]+ -> 1 over 16 paired "
                                           "episodes \\([0-9]+ worse, 0 better; McNemar exact one-sided p")))
      << output;
}

TEST(Regress, BadSuitesAreRefusedWithTheirLocation) {
  const auto dir = tempDir("regress-bad");
  const std::string scene = sourcePath("scenes/small_open.yaml");
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {"cases:\n  - {name: a, scene: " + scene + ", expect: {max_colisions: 0}}\n", ":2:"},
      {"cases:\n  - {name: 'a b', scene: " + scene + "}\n", "may hold only letters"},
      {"cases:\n  - {name: a, scene: " + scene + "}\n  - {name: a, scene: " + scene + "}\n", "named twice"},
      {"cases:\n  - {name: a, scene: nowhere.yaml}\n", "nowhere.yaml"},
      {"cases:\n  - {name: a, scene: " + scene + ", agent: {name: nope}}\n", "unknown agent 'nope'"},
      {"cases:\n  - {name: a, scene: " + scene + ", episodes: 0}\n", "'cases[0].episodes'"},
  };
  for (const auto& c : cases) {
    const std::string suite = writeFile(dir / "suite.yaml", c.text);
    const auto [code, output] = runAuvlab("regress " + suite + " --record " + (dir / "r").string());
    EXPECT_EQ(code, 2) << c.text << output;
    EXPECT_TRUE(contains(output, c.message)) << c.text << output;
    EXPECT_FALSE(fs::exists(dir / "r" / "record.json")) << c.text;
  }
  const std::string good = writeFile(dir / "good.yaml", "cases:\n  - {name: a, scene: " + scene + "}\n");
  auto [code, output] = runAuvlab("regress " + good + " --check " + (dir / "none").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "no regression record here")) << output;
  std::tie(code, output) = runAuvlab("regress " + good);
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "give --record DIR or --check DIR")) << output;
}

TEST(Regress, ACaseChangedSinceItsRecordIsNotComparedWithItButNamedToBeRecordedAgain) {
  // Another seed pairs other episodes with the recorded ones: no verdict on them, a finding naming the
  // change; recording that case again (the others keep their record) makes the suite hold.
  const auto dir = tempDir("regress-changed");
  const std::string suite = writeSuite(dir), record = (dir / "record").string() + "/";  // a trailing slash
  ASSERT_EQ(runAuvlab(withPlugin("steer", "regress " + suite + " --record " + record)).first, 0);
  std::string text = readFile(suite);
  text.replace(text.find("seed: 4"), 7, "seed: 5");
  writeFile(suite, text);
  auto [code, output] = runAuvlab(withPlugin("steer", "regress " + suite + " --check " + record));
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  EXPECT_TRUE(contains(output, "the case as recorded: seed 4 -> 5 since the record")) << output;
  EXPECT_TRUE(fs::exists(dir / "record.check")) << "the work folder is beside the record, not in it";
  std::tie(code, output) =
      runAuvlab(withPlugin("steer", "regress " + suite + " --record " + record + " --case pillars-steer"));
  ASSERT_EQ(code, 0) << output;
  std::tie(code, output) = runAuvlab(withPlugin("steer", "regress " + suite + " --check " + record));
  EXPECT_EQ(code, 0) << output;
}
