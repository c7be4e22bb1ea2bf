// `auvlab tune` (issue 38, docs/tuning.md) with real Optuna and real auvlab processes: a study of three
// tiny DQN trials on learning_basic starts at the declared defaults, writes its records, and its
// best.yaml is an experiment file's agent entry; a study stopped by SIGTERM resumes with --resume to
// three finished trials; bad input is exit 2 before any trial runs. First, the declarations the search
// spaces come from (plugin_api/params.h).
#include <gtest/gtest.h>

#include <csignal>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "auvlab/plugin_api/params.h"
#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
/// The tiny study of the tests: 3 trials of 4 training episodes, evaluated after 2 and 4 on 2 episodes.
std::string tinyStudy(const fs::path& out, int jobs) {
  return "tune " + sourcePath("scenes/learning_basic.yaml") +
         " --agent dqn --trials 3 --episodes 4 --eval-at 2,4 --eval-episodes 2 --jobs " +
         std::to_string(jobs) + " --out " + out.string();
}

/// The declared defaults of a learner's searched parameters, from `auvlab plugins --json`.
std::map<std::string, std::string> searchedDefaults(const std::string& alias) {
  const fs::path json = tempDir("tune-plugins") / "plugins.json";
  std::system((binaryPath("bin/auvlab") + " plugins --json > " + json.string()).c_str());
  const auto plugins = nlohmann::json::parse(readFile(json.string()));
  std::map<std::string, std::string> out;
  for (const auto& p : plugins["plugins"])
    if (p["alias"] == alias)
      for (const auto& d : p["params"])
        if (d.contains("search")) out[d["name"].get<std::string>()] = d["default"].get<std::string>();
  return out;
}

/// The number of rows of trials.csv whose state is one of `states`.
int rowsIn(const fs::path& trials_csv, const std::vector<std::string>& states) {
  int n = 0;
  for (const auto& s : csvColumn(trials_csv, "state"))
    n += std::find(states.begin(), states.end(), s) != states.end();
  return n;
}
}  // namespace

TEST(TuneSearchSpace, ADeclaredSpaceMustFitItsParameterAndHoldItsDefault) {
  using auvlab::ParamDecl;
  using auvlab::ParamSearch;
  const ParamDecl lr = ParamDecl::real("lr", 1e-3, 1e-7, 1.0, "step size").searched(1e-4, 3e-3, true);
  EXPECT_TRUE(lr.isSearched());
  EXPECT_EQ(lr.search.kind, ParamSearch::Kind::Range);
  EXPECT_TRUE(lr.search.log);
  EXPECT_FALSE(ParamDecl::real("lr", 1e-3, 1e-7, 1.0, "").isSearched());
  const ParamDecl group =
      ParamDecl::text("group", "bearing", {"bearing", "preset", "none"}, "").searchedAmong();
  EXPECT_EQ(group.search.choices, (std::vector<std::string>{"bearing", "preset", "none"}));
  EXPECT_EQ(ParamDecl::flag("masking", true, "").searchedAmong().search.choices,
            (std::vector<std::string>{"false", "true"}));
  EXPECT_EQ(ParamDecl::integer("n", 3, 1, 100, "").searched(1, 5).search.high, 5);

  const auto refusal = [](const std::function<ParamDecl()>& declare) -> std::string {
    try {
      declare();
    } catch (const std::logic_error& e) {
      return e.what();
    }
    return "";
  };
  const ParamDecl real = ParamDecl::real("lr", 1e-3, 1e-7, 1.0, "");
  EXPECT_NE(refusal([&] { return real.searched(1e-2, 1e-1, true); }).find("default 0.001 is outside"),
            std::string::npos);
  EXPECT_NE(refusal([&] { return real.searched(1e-4, 2.0); }).find("not inside the accepted"),
            std::string::npos);
  EXPECT_NE(refusal([] {
              return ParamDecl::real("eps", 0.01, 0.0, 1.0, "").searched(0.0, 0.1, true);
            }).find("log-uniform needs low > 0"),
            std::string::npos);
  EXPECT_NE(refusal([&] { return real.searched(1e-2, 1e-3); }).find("not a range"), std::string::npos);
  EXPECT_NE(refusal([&] {
              return real.searchedAmong({"a", "b"});
            }).find("choices, but the parameter is real"),
            std::string::npos);
  EXPECT_NE(
      refusal([] { return ParamDecl::integer("n", 3, 1, 100, "").searched(1.5, 5); }).find("whole bounds"),
      std::string::npos);
  const ParamDecl text = ParamDecl::text("group", "bearing", {"bearing", "preset"}, "");
  EXPECT_NE(refusal([&] { return text.searched(0, 1); }).find("a range, but the parameter is string"),
            std::string::npos);
  EXPECT_NE(refusal([&] {
              return text.searchedAmong({"preset", "other"});
            }).find("'other' is not a value"),
            std::string::npos);
  EXPECT_NE(refusal([&] { return text.searchedAmong({"preset"}); }).find("fewer than two"),
            std::string::npos);
  EXPECT_NE(refusal([] {
              return ParamDecl::text("g", "bearing", {"bearing", "preset", "none"}, "")
                  .searchedAmong({"preset", "none"});
            }).find("the default 'bearing' is not among"),
            std::string::npos);
  // withSearch, as the learners declare theirs: by name, each name once and declared.
  const std::vector<ParamDecl> decls = {real, text};
  const auto searched = auvlab::withSearch(decls, {{"group", ParamSearch::among()}});
  EXPECT_FALSE(searched[0].isSearched());
  EXPECT_TRUE(searched[1].isSearched());
  EXPECT_NE(refusal([&] {
              return auvlab::withSearch(decls, {{"width", ParamSearch::range(1, 2)}})[0];
            }).find("no such parameter"),
            std::string::npos);
  EXPECT_NE(refusal([&] {
              return auvlab::withSearch(
                  decls, {{"group", ParamSearch::among()}, {"group", ParamSearch::among()}})[0];
            }).find("given twice"),
            std::string::npos);
}

TEST(Tune, AStudyStartsAtTheDeclaredDefaultsWritesItsRecordsAndItsBestIsAnExperimentEntry) {
  const fs::path dir = tempDir("tune");
  const fs::path study = dir / "study";
  auto [rc, out] = runAuvlab(tinyStudy(study, 2));
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("trial 1/3 started"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(study / "journal.log"));

  // trials.csv: three finished trials, trial 0 at the declared defaults.
  const fs::path csv = study / "trials.csv";
  ASSERT_EQ(csvRows(csv), 3) << readFile(csv.string());
  EXPECT_EQ(csvColumn(csv, "number"), (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_EQ(rowsIn(csv, {"COMPLETE", "PRUNED"}), 3) << readFile(csv.string());
  const auto defaults = searchedDefaults("dqn");
  ASSERT_EQ(defaults.size(), 5u);  // lr, gamma, epsilon_decay, batch_size, n_step
  for (const auto& [name, value] : defaults) {
    const auto column = csvColumn(csv, name);
    ASSERT_EQ(column.size(), 3u) << name;
    EXPECT_DOUBLE_EQ(std::stod(column[0]), std::stod(value)) << name;
  }
  EXPECT_EQ(csvColumn(csv, "note")[0], "the declared defaults");
  for (const auto& v : csvColumn(csv, "value_at_2")) EXPECT_FALSE(v.empty());

  // study.json: what was run, on which seeds, how it was sampled and pruned, and the best trial.
  const auto record = nlohmann::json::parse(readFile((study / "study.json").string()));
  EXPECT_EQ(record["agent"], "dqn");
  EXPECT_EQ(record["episodes"], 4);
  EXPECT_EQ(record["eval_at"], nlohmann::json::array({2, 4}));
  EXPECT_EQ(record["eval_episodes"], 2);
  EXPECT_EQ(record["seeds"]["train"], 900001);
  EXPECT_EQ(record["seeds"]["eval"], 990001);
  EXPECT_EQ(record["sampler"]["name"], "TPESampler");
  EXPECT_EQ(record["pruner"]["name"], "MedianPruner");
  EXPECT_FALSE(record["revision"].get<std::string>().empty());
  ASSERT_TRUE(record["best"].is_object());
  EXPECT_EQ(record["search_space"].size(), 5u);

  // best.yaml in an experiment file is a valid agent entry.
  const std::string best = readFile((study / "best.yaml").string());
  EXPECT_EQ(best.rfind("# auvlab tune study ", 0), 0u) << best;
  EXPECT_NE(best.find("- {label: dqn, name: dqn, params: {"), std::string::npos) << best;
  std::string entry;
  std::stringstream lines(best);
  for (std::string line; std::getline(lines, line);) entry += "  " + line + "\n";
  const std::string experiment =
      writeFile(dir / "tuned.yaml",
                "name: tuned\ndescription: the study's best entry\nseeds: [1]\n"
                "train_episodes: 4\neval_episodes: 2\nscenes:\n  - {file: " +
                    sourcePath("scenes/learning_basic.yaml") + ", label: basic}\nagents:\n" + entry);
  auto [check_rc, check_out] = runAuvlab("experiment " + experiment + " --check");
  EXPECT_EQ(check_rc, 0) << check_out << readFile(experiment);
  EXPECT_NE(check_out.find("basic/dqn/seed-1"), std::string::npos) << check_out;

  // The study's directory is its own: a second run without --resume is refused; with it, a finished
  // study runs nothing.
  EXPECT_EQ(runAuvlab(tinyStudy(study, 2)).first, 2);
  auto [again_rc, again_out] = runAuvlab(tinyStudy(study, 2) + " --resume");
  EXPECT_EQ(again_rc, 0) << again_out;
  EXPECT_NE(again_out.find("nothing to run"), std::string::npos) << again_out;
  EXPECT_EQ(csvRows(csv), 3);
}

TEST(Tune, AStudyStoppedBySigtermResumesToThreeFinishedTrials) {
  const fs::path dir = tempDir("tune-stop");
  const fs::path study = dir / "study";
  const fs::path csv = study / "trials.csv";
  const pid_t pid = startAuvlab(tinyStudy(study, 1), (dir / "first.log").string());
  // Stop it as its second trial starts (trial 0 is recorded, trial 1's processes begin).
  ASSERT_TRUE(waitUntil([&] { return csvRows(csv) >= 1; }, 60)) << readFile((dir / "first.log").string());
  ::kill(pid, SIGTERM);
  EXPECT_EQ(waitExit(pid), 5) << readFile((dir / "first.log").string());
  const int finished_before = rowsIn(csv, {"COMPLETE", "PRUNED"});
  EXPECT_LT(finished_before, 3) << "the study finished before it could be stopped";
  EXPECT_EQ(csvColumn(csv, "note")[0], "the declared defaults");

  auto [rc, out] = runAuvlab(tinyStudy(study, 1) + " --resume");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(rowsIn(csv, {"COMPLETE", "PRUNED"}), 3) << readFile(csv.string());
  // Every other row is a trial the stop interrupted, and each was run again with its parameters.
  const auto states = csvColumn(csv, "state"), notes = csvColumn(csv, "note");
  int interrupted = 0, reruns = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i] == "FAIL") {
      EXPECT_NE(notes[i].find("interrupted"), std::string::npos) << notes[i];
      ++interrupted;
    }
    reruns += notes[i].find("rerun of trial") != std::string::npos;
  }
  EXPECT_EQ(interrupted, reruns) << readFile(csv.string());
  EXPECT_EQ(static_cast<int>(states.size()), 3 + interrupted);
  const auto record = nlohmann::json::parse(readFile((study / "study.json").string()));
  EXPECT_EQ(record["sessions"].size(), 2u);
  EXPECT_EQ(record["counts"]["counted"], 3);
}

TEST(Tune, BadInputIsExitTwoBeforeAnyTrialRuns) {
  const fs::path dir = tempDir("tune-bad");
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  const auto refused = [&](const std::string& args, const std::string& expected) {
    auto [rc, out] = runAuvlab("tune " + scene + " --episodes 4 --out " + (dir / "s").string() + " " + args);
    EXPECT_EQ(rc, 2) << args << "\n" << out;
    EXPECT_NE(out.find(expected), std::string::npos) << args << "\n" << out;
    EXPECT_FALSE(fs::exists(dir / "s" / "journal.log")) << args;
  };
  refused("--agent greedy", "unknown learner 'greedy'");
  refused("--agent dqn --search lr,hidden", "'hidden' of learner 'dqn' is not searchable");
  refused("--agent dqn --search nonsense", "declares no parameter 'nonsense'");
  refused("--agent dqn --train-seed 1", "outside the tuning seeds [900000, 999999]");
  refused("--agent dqn --eval-seed 100001", "outside the tuning seeds [900000, 999999]");
  refused("--agent dqn --eval-seed 900001", "the evaluation episodes would be training episodes");
  refused("--agent dqn --eval-at 2,8", "--eval-at: 8 is beyond --episodes 4");
  refused("--agent dqn --set agent.params.seed=5",
          "the learner's seed of a study must be in the tuning seeds");
  refused("--agent dqn --set agent.params.lr=7", "lr");
  writeFile(dir / "afile", "mine\n");
  auto [rc, out] = runAuvlab("tune " + scene + " --agent dqn --episodes 4 --out " + (dir / "afile").string());
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--out is not a folder"), std::string::npos) << out;
  EXPECT_EQ(readFile((dir / "afile").string()), "mine\n");
}

// The study records its scene's path and overrides; an edit of the file (or of one it includes) between
// sessions would mix two worlds' trials, so --resume compares the scene with what a trial ran.
TEST(Tune, AResumeAfterTheSceneFileWasEditedIsRefused) {
  const fs::path dir = tempDir("tune-scene-edited");
  const fs::path scene = dir / "world.yaml";
  writeStepLimitedScene(scene, 30);
  const std::string study = "tune " + scene.string() +
                            " --agent dqn --episodes 2 --eval-at 2 --eval-episodes 1 --jobs 1 --out " +
                            (dir / "study").string();
  auto [rc, out] = runAuvlab(study + " --trials 1");
  ASSERT_EQ(rc, 0) << out;
  writeStepLimitedScene(scene, 31);
  std::tie(rc, out) = runAuvlab(study + " --trials 2 --resume");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("not the world the study's trials ran (scene.episode.max_steps 30 -> 31"),
            std::string::npos)
      << out;
  writeStepLimitedScene(scene, 30);
  std::tie(rc, out) = runAuvlab(study + " --trials 2 --resume");
  EXPECT_EQ(rc, 0) << out;
}
