// Collision-regression suites (`auvlab regress`, issue 42): record a suite, check it against the record,
// catch a changed build of a plugin naming the case, the expectation, the episode and the step, and
// the replay command that reproduces the episode alone; paired rates that tell noise from a real
// increase; JUnit XML; bad suites refused with their location.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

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

/// A suite of one case, greedy pursuit for two short episodes on the small scene, with EXPECT.
std::string writeGreedySuite(const fs::path& file, const std::string& expect,
                             const std::string& name = "greedy") {
  return writeFile(file, "name: " + name +
                             "\ncases:\n  - name: a\n    scene: " + sourcePath("scenes/small_open.yaml") +
                             "\n    set: {episode.max_steps: 60}\n    agent: {name: greedy}\n    seed: 3\n"
                             "    episodes: 2\n    expect: " +
                             expect + "\n");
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
    std::string text, message, also = "";
  };
  const Case cases[] = {
      {"cases:\n  - {name: a, scene: " + scene + ", expect: {max_colisions: 0}}\n", ":2:"},
      {"cases:\n  - {name: 'a b', scene: " + scene + "}\n", "1 to 100 letters"},
      {"cases:\n  - {name: a, scene: " + scene + "}\n  - {name: a, scene: " + scene + "}\n", "named twice"},
      {"cases:\n  - {name: a, scene: nowhere.yaml}\n", "nowhere.yaml"},
      {"cases:\n  - {name: a, scene: " + scene + ", agent: {name: nope}}\n", "unknown agent 'nope'"},
      {"cases:\n  - {name: a, scene: " + scene + ", episodes: 0}\n", "'cases[0].episodes'"},
      // Each at the suite's own line: the entry that caused it, not a --set of the command line.
      {"cases:\n  - {name: a, scene: " + scene + ", set: {episode.max_steps: abc}}\n",
       "suite.yaml:2:", "case 'a': episode.max_steps = abc: "},
      {"cases:\n  - {name: a, scene: " + scene + ", set: {episode.max_stepz: 9}}\n",
       "suite.yaml:2:", "case 'a': episode.max_stepz = 9"},
      {"cases:\n  - {name: a, scene: " + scene + ", agent: {name: nope}}\n", "suite.yaml:2:", "case 'a': "},
      {"cases:\n  - {name: a, scene: " + scene + ", supervisor: nope}\n", "suite.yaml:2:", "case 'a': "},
      {"cases:\n  - {name: 'a b', scene: " + scene + "}\n", "suite.yaml:2:"},
      {"cases:\n  - {name: a, scene: " + scene + "}\n  - {name: a, scene: " + scene + "}\n", "suite.yaml:3:"},
      {"cases: []\n", "suite.yaml:1:", "the list is empty"},
      {"cases:\n  - {name: a, scene: " + scene + ", expect: {}}\n", "suite.yaml:2:", "could never fail"},
  };
  for (const auto& c : cases) {
    const std::string suite = writeFile(dir / "suite.yaml", c.text);
    const auto [code, output] = runAuvlab("regress " + suite + " --record " + (dir / "r").string());
    EXPECT_EQ(code, 2) << c.text << output;
    EXPECT_TRUE(contains(output, c.message)) << c.text << output;
    EXPECT_TRUE(contains(output, c.also)) << c.text << output;
    EXPECT_FALSE(fs::exists(dir / "r" / "record.json")) << c.text;
  }
  // The names a build system makes tests of (--list) are checked too: no path, no name twice.
  const std::string expect = ", expect: {max_collisions: 0}}\n";
  for (const auto& [text, where] :
       {std::pair<std::string, std::string>{"cases:\n  - {name: '../x', scene: " + scene + expect,
                                            "list.yaml:2:"},
        {"cases:\n  - {name: a, scene: " + scene + expect + "  - {name: a, scene: " + scene + expect,
         "list.yaml:3:"}}) {
    const auto [code, output] = runAuvlab("regress " + writeFile(dir / "list.yaml", text) + " --list");
    EXPECT_EQ(code, 2) << text << output;
    EXPECT_TRUE(contains(output, where)) << text << output;
  }
  // --list lists; an option of a run beside it is a mistake, not ignored.
  const std::string listed = writeFile(dir / "good.yaml", "cases:\n  - {name: a, scene: " + scene + expect);
  for (const char* other : {"--check r", "--record r", "--case a", "--jobs 2", "--junit j.xml", "--work w"}) {
    const auto [code, output] = runAuvlab("regress " + listed + " --list " + other);
    EXPECT_EQ(code, 2) << other << output;
    EXPECT_TRUE(contains(output, "excludes")) << other << output;
  }
  const std::string good = writeFile(
      dir / "good.yaml", "cases:\n  - {name: a, scene: " + scene + ", expect: {max_collisions: 0}}\n");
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

TEST(Regress, ACheckRefusesAWorkFolderInOrAroundItsRecordAndLeavesTheRecordAsItWas) {
  // A rerun into the record itself would replace the recorded runs and compare the rerun with itself.
  const auto dir = tempDir("regress-work");
  const std::string suite = writeGreedySuite(dir / "suite.yaml", "{same_as_record: true}");
  const std::string record = (dir / "record").string();
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record).first, 0);
  const std::string rows = readFile((dir / "record" / "cases" / "a" / "episodes.csv").string()),
                    json = readFile((dir / "record" / "record.json").string());
  for (const std::string& work : {record, record + "/", record + "/cases/a", dir.string()}) {
    const auto [code, output] = runAuvlab("regress " + suite + " --check " + record + " --work " + work);
    EXPECT_EQ(code, 2) << work << output;
    EXPECT_TRUE(contains(output, "would overwrite the record")) << work << output;
  }
  EXPECT_EQ(readFile((dir / "record" / "cases" / "a" / "episodes.csv").string()), rows);
  EXPECT_EQ(readFile((dir / "record" / "record.json").string()), json);
  const auto [code, output] =
      runAuvlab("regress " + suite + " --check " + record + " --work " + (dir / "elsewhere").string());
  EXPECT_EQ(code, 0) << "a folder beside the record is fine: " << output;
}

TEST(Regress, ARecordThatBreaksItsOwnExpectationsIsNotWrittenAndAnEarlierOneIsKept) {
  const auto dir = tempDir("regress-own-limits");
  const std::string record = (dir / "record").string();
  const std::string suite = writeGreedySuite(dir / "suite.yaml", "{same_as_record: true}");
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record).first, 0);
  const std::string json = readFile((dir / "record" / "record.json").string());
  writeGreedySuite(dir / "suite.yaml", "{max_path_length_m: 0.001, same_as_record: true}");
  const auto [code, output] = runAuvlab("regress " + suite + " --record " + record);
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  EXPECT_TRUE(contains(output, "FAIL  a")) << output;
  EXPECT_TRUE(contains(output, "max_path_length_m 0.001: ")) << output;
  EXPECT_TRUE(contains(output, "not recorded")) << output;
  EXPECT_EQ(readFile((dir / "record" / "record.json").string()), json) << "the earlier record stands";
  EXPECT_FALSE(fs::exists(dir / "record" / ".staging"));
}

TEST(Regress, ARecordGoesIntoANewFolderOrItsSuitesRecordAndDropsTheCasesTheSuiteNoLongerHas) {
  const auto dir = tempDir("regress-record-folder");
  fs::create_directories(dir / "mine");
  const std::string mine = writeFile(dir / "mine" / "notes.txt", "my own file\n");
  const std::string suite = writeGreedySuite(dir / "suite.yaml", "{same_as_record: true}");
  auto [code, output] = runAuvlab("regress " + suite + " --record " + (dir / "mine").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "holds other files and no regression record")) << output;
  EXPECT_EQ(readFile(mine), "my own file\n");
  const std::string record = (dir / "record").string();
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record).first, 0);
  const std::string other = writeGreedySuite(dir / "other.yaml", "{same_as_record: true}", "other");
  std::tie(code, output) = runAuvlab("regress " + other + " --record " + record);
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "the record of suite 'greedy' (suite.yaml), not of 'other' (other.yaml)"))
      << output;
  // A record's case names are input: one that is a path is dropped from record.json, and nothing outside
  // the record's cases/ is removed for it.
  fs::create_directories(dir / "victim");
  writeFile(dir / "victim" / "keep.txt", "keep\n");
  std::string json = readFile((dir / "record" / "record.json").string());
  json.replace(json.find("\"cases\": {"), 10, "\"cases\": {\"../../victim\": {}, ");
  writeFile(dir / "record" / "record.json", json);
  // Case a renamed b: recording the whole suite keeps b and drops a.
  std::string text = readFile(suite);
  text.replace(text.find("name: a"), 7, "name: b");
  writeFile(suite, text);
  std::tie(code, output) = runAuvlab("regress " + suite + " --record " + record);
  ASSERT_EQ(code, 0) << output;
  EXPECT_TRUE(contains(output, "dropped case a")) << output;
  EXPECT_TRUE(contains(output, "dropped case ../../victim")) << output;
  EXPECT_EQ(readFile((dir / "victim" / "keep.txt").string()), "keep\n");
  // What a first --record stopped before its record.json leaves is not "other files".
  fs::create_directories(dir / "stopped" / ".staging" / "cases");
  fs::create_directories(dir / "stopped" / "cases" / "b");
  std::tie(code, output) = runAuvlab("regress " + suite + " --record " + (dir / "stopped").string());
  EXPECT_EQ(code, 0) << output;
  EXPECT_FALSE(fs::exists(dir / "record" / "cases" / "a"));
  EXPECT_FALSE(contains(readFile((dir / "record" / "record.json").string()), "\"a\""));
  std::tie(code, output) = runAuvlab("regress " + suite + " --check " + record);
  EXPECT_EQ(code, 0) << output;
}

TEST(Regress, AnEarlierJUnitReportIsRemovedWhenACheckCannotRunAndNoOtherFileIsReplaced) {
  const auto dir = tempDir("regress-junit");
  const std::string suite = writeGreedySuite(dir / "suite.yaml", "{same_as_record: true}");
  const std::string record = (dir / "record").string(), junit = (dir / "junit.xml").string();
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record).first, 0);
  auto [code, output] = runAuvlab("regress " + suite + " --check " + record + " --junit " + junit);
  ASSERT_EQ(code, 0) << output;
  ASSERT_TRUE(fs::exists(junit));
  const std::string broken = writeFile(dir / "broken.yaml", "cases:\n  - {name: a, scene: nowhere.yaml}\n");
  std::tie(code, output) = runAuvlab("regress " + broken + " --check " + record + " --junit " + junit);
  EXPECT_EQ(code, 2) << output;
  EXPECT_FALSE(fs::exists(junit)) << "a passing report of an earlier check must not stand for this one";
  const std::string text = readFile(suite);
  std::tie(code, output) = runAuvlab("regress " + suite + " --check " + record + " --junit " + suite);
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "not a JUnit report")) << output;
  EXPECT_EQ(readFile(suite), text);
  writeFile(dir / "plain", "a file\n");
  std::tie(code, output) =
      runAuvlab("regress " + suite + " --check " + record + " --junit " + (dir / "plain" / "j.xml").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "cannot make its folder")) << output;
  EXPECT_FALSE(contains(output, "ok    a")) << "refused before any case runs: " << output;
  std::tie(code, output) = runAuvlab("regress " + suite + " --check " + record + " --junit " +
                                     (dir / "new" / "sub" / "j.xml").string());
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(fs::exists(dir / "new" / "sub" / "j.xml")) << "its folder made: " << output;
}

TEST(Regress, ARowThatDiffersNamesItsColumnWithDigitsEnoughToTellTheValuesApart) {
  // The record's episodes.csv changed by hand (its trajectories as they were): the return of episode 0
  // by one part in a million, then its collision flag.
  const auto dir = tempDir("regress-row");
  const std::string suite = writeGreedySuite(dir / "suite.yaml", "{same_as_record: true}");
  const std::string record = (dir / "record").string();
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record).first, 0);
  const fs::path csv = dir / "record" / "cases" / "a" / "episodes.csv";
  const std::string original = readFile(csv.string());
  const auto header = original.substr(0, original.find('\n'));
  auto column = [&](const std::string& name) {
    const auto at = ("," + header + ",").find("," + name + ",");
    return static_cast<int>(std::count(header.begin(), header.begin() + static_cast<long>(at), ','));
  };
  auto changed = [&](int k, const std::function<std::string(const std::string&)>& edit) {
    std::string row =
        original.substr(header.size() + 1, original.find('\n', header.size() + 1) - header.size() - 1);
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    f[static_cast<std::size_t>(k)] = edit(f[static_cast<std::size_t>(k)]);
    std::string out;
    for (const auto& x : f) out += (out.empty() ? "" : ",") + x;
    return header + "\n" + out + original.substr(header.size() + 1 + row.size());
  };
  writeFile(csv, changed(column("return"), [](const std::string& v) {
              char buf[40];
              std::snprintf(buf, sizeof buf, "%.9g", std::stod(v) * (1 + 1e-6));
              return std::string(buf);
            }));
  auto [code, output] = runAuvlab("regress " + suite + " --check " + record);
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(output, m,
                                std::regex("episode 0, its return is (\\S+), recorded (\\S+) \\(differs by")))
      << output;
  EXPECT_NE(m[1].str(), m[2].str()) << output;
  writeFile(csv, changed(column("collision"), [](const std::string& v) { return v == "0" ? "1" : "0"; }));
  std::tie(code, output) = runAuvlab("regress " + suite + " --check " + record);
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  EXPECT_TRUE(std::regex_search(output, std::regex("episode 0, its collision is [01], recorded [01]\n")))
      << output;
  // A NaN is within no tolerance of a number (|x - NaN| <= tol is false, and so was |x - NaN| > tol).
  writeFile(csv, changed(column("return"), [](const std::string&) { return std::string("nan"); }));
  std::tie(code, output) = runAuvlab("regress " + suite + " --check " + record);
  EXPECT_EQ(code, auvlab::kExitRegression) << output;
  EXPECT_TRUE(std::regex_search(output, std::regex("episode 0, its return is \\S+, recorded nan"))) << output;
}

TEST(Regress, ARecordOfTheRightSyntaxButAnotherShapeIsBadInputNamingIt) {
  const auto dir = tempDir("regress-shape");
  const std::string suite = writeGreedySuite(dir / "suite.yaml", "{same_as_record: true}");
  const fs::path record = dir / "record";
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record.string()).first, 0);
  const std::string json = readFile((record / "record.json").string());
  const auto edited = [&](const std::string& from, const std::string& to) {
    const auto at = json.find(from);
    if (at == std::string::npos) ADD_FAILURE() << "record.json holds no " << from << ":\n" << json;
    return at == std::string::npos ? json : json.substr(0, at) + to + json.substr(at + from.size());
  };
  // What is not a record's shape (cases not a mapping, the format not text; a case not a mapping, which
  // a --record replaces): exit 2.
  for (const auto& [text, recording_too] :
       {std::pair{edited("\"cases\": {", "\"cases\": [], \"was\": {"), true},
        {edited("\"format\": \"auvlab-regression-record\"", "\"format\": 1"), true},
        {edited("\"a\": {", "\"a\": 5, \"was\": {"), false}}) {
    for (const char* how : {" --check ", " --record "}) {
      if (std::string(how) == " --record " && !recording_too) continue;
      writeFile(record / "record.json", text);
      const auto [code, output] = runAuvlab("regress " + suite + how + record.string());
      EXPECT_EQ(code, 2) << how << text << output;
      EXPECT_TRUE(contains(output, (record / "record.json").string())) << how << text << output;
    }
  }
  // A recorded value of another type is a case that changed since its record, named as such.
  for (const std::string& text : {edited("\"episodes\": 2", "\"episodes\": \"two\""),
                                  edited("\"name\": \"greedy\",\n        \"params\": {}", "\"name\": 5")}) {
    writeFile(record / "record.json", text);
    const auto [code, output] = runAuvlab("regress " + suite + " --check " + record.string());
    EXPECT_EQ(code, auvlab::kExitRegression) << text << output;
    EXPECT_TRUE(contains(output, "since the record (record it again: --record --case a)")) << text << output;
  }
}

TEST(Regress, TheSameBuildOfAPluginLoadedFromAnotherPathIsNotNotedAsAnotherAgent) {
  const auto dir = tempDir("regress-moved-plugin");
  const std::string suite = writeFile(
      dir / "suite.yaml", "cases:\n  - name: a\n    scene: " + sourcePath("scenes/small_open.yaml") +
                              "\n    set: {episode.max_steps: 60}\n"
                              "    agent: {name: test_steer}\n    episodes: 2\n"
                              "    expect: {same_as_record: true}\n");
  const std::string record = (dir / "record").string();
  ASSERT_EQ(runAuvlab(withPlugin("steer", "regress " + suite + " --record " + record)).first, 0);
  fs::create_directories(dir / "moved");
  const fs::path moved = dir / "moved" / "libauvlab_plugin_test_steer.so";
  fs::copy_file(kPlugins + "/steer/libauvlab_plugin_test_steer.so", moved);
  const auto [code, output] =
      runAuvlab("--plugin " + moved.string() + " regress " + suite + " --check " + record);
  EXPECT_EQ(code, 0) << output;
  EXPECT_FALSE(contains(output, "agent identity differs")) << "the same file by its checksum: " << output;
}

TEST(Regress, ASceneFileChangedSinceTheRecordIsNotedWithTheFirstKeyThatDiffers) {
  // The case's definition is the same (the same scene file, overrides, agent, seed); the file's content
  // is not: the check names the resolved key that differs beside its verdict.
  const auto dir = tempDir("regress-scene-changed");
  const std::string scene =
      writeFile(dir / "scene.yaml", "include: " + sourcePath("scenes/small_open.yaml") + "\n");
  const std::string suite = writeFile(dir / "suite.yaml",
                                      "cases:\n  - name: a\n    scene: scene.yaml\n"
                                      "    set: {episode.max_steps: 60}\n    episodes: 2\n"
                                      "    expect: {same_as_record: true}\n");
  const std::string record = (dir / "record").string();
  ASSERT_EQ(runAuvlab("regress " + suite + " --record " + record).first, 0);
  auto [code, output] = runAuvlab("regress " + suite + " --check " + record);
  EXPECT_EQ(code, 0) << output;
  EXPECT_FALSE(contains(output, "resolved scene differs")) << output;
  writeFile(scene, readFile(scene) + "description: moved by hand\n");
  std::tie(code, output) = runAuvlab("regress " + suite + " --check " + record);
  EXPECT_EQ(code, 0) << "the episodes are the same: " << output;
  EXPECT_TRUE(contains(output, "note: the resolved scene differs from the record's (scene.description "))
      << output;
  EXPECT_TRUE(contains(output, "-> moved by hand)")) << output;
}
