// The experiment runner and the report: a 2 scenes x 2 agents x 2 seeds grid runs; the same grid
// interrupted mid-way and run again produces byte-identical episodes.csv files; the report writes every
// figure and a cell table whose numbers are the cells' summary.json; bad files fail with FILE:LINE:COL.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "auvlab/run/run_lock.h"
#include "run_json.h"
#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
constexpr const char* kTinyLearner =
    "{name: dhea_mecd, params: {warmup_steps: 40, batch_size: 16, buffer_size: 2000}}";

/// A grid of 4-episode trainings and 3-episode evaluations on learning_basic cut to 40 steps: the scene
/// as s18 (and with `s9`, the 9-feature preset as s9), the given seeds and agent entries.
std::string gridFile(const fs::path& dir, const std::string& seeds, bool s9, const std::string& agents) {
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  std::string text =
      "name: tiny\ndescription: the runner's test grid\nseeds: " + seeds +
      "\ntrain_episodes: 4\neval_episodes: 3\ncheckpoint_every: 2\nscenes:\n  - {file: " + scene +
      ", label: s18, set: {episode.max_steps: 40}}\n";
  if (s9)
    text += "  - {file: " + scene + ", label: s9, set: {episode.max_steps: 40, observation.preset: 9}}\n";
  return writeFile(dir / "tiny.yaml", text + "agents:\n" + agents);
}

std::string tinyExperiment(const fs::path& dir) {
  return gridFile(dir, "[1, 2]", true, std::string("  - ") + kTinyLearner + "\n  - {name: greedy}\n");
}

std::vector<fs::path> episodeFiles(const fs::path& root) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(root / "cells"))
    if (e.path().filename() == "episodes.csv") out.push_back(fs::relative(e.path(), root));
  std::sort(out.begin(), out.end());
  return out;
}

// Counts cells/<scene>/<agent>/seed-<S>/cell.json while cells are being written: the atomic writes'
// temporary files appear and are renamed away under the iterator, so a vanished entry must not throw.
int doneCells(const fs::path& root) {
  int n = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(root / "cells", ec), end; !ec && it != end; it.increment(ec))
    n += it->path().filename() == "cell.json";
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

  // The pooled rates: per scene and agent, the seeds' evaluation episodes together.
  const std::string md = readFile((report / "report.md").string());
  const std::string row = "| s18 | greedy | 2 | 6 | ";
  const auto at = md.find(row);
  ASSERT_NE(at, std::string::npos) << md;
  double pooled = 0;
  for (const char* seed : {"seed-1", "seed-2"})
    pooled += nlohmann::json::parse(
                  readFile((a / "cells/s18/greedy" / seed / "eval/summary.json").string()))["success_rate"]
                  .get<double>() /
              2;
  EXPECT_EQ(std::stoi(md.substr(at + row.size())), static_cast<int>(std::lround(100 * pooled))) << md;

  // The paired comparison: dhea_mecd against greedy on the same evaluation episodes, seed by seed.
  int only_dhea = 0, only_greedy = 0;
  for (const char* seed : {"seed-1", "seed-2"}) {
    const auto d = csvColumn(a / "cells/s18/dhea_mecd" / seed / "eval/episodes.csv", "success");
    const auto g = csvColumn(a / "cells/s18/greedy" / seed / "eval/episodes.csv", "success");
    ASSERT_EQ(d.size(), 3u);
    ASSERT_EQ(g.size(), 3u);
    for (std::size_t i = 0; i < d.size(); ++i) {
      only_dhea += d[i] == "1" && g[i] != "1";
      only_greedy += g[i] == "1" && d[i] != "1";
    }
  }
  EXPECT_NE(md.find("| s18 | greedy | 6 | " + std::to_string(only_dhea) + " / " +
                    std::to_string(only_greedy) + " | "),
            std::string::npos)
      << md;

  // A cell record that is refused gives exit 2 naming the record (and where in it), the report as it
  // was: a record naming a mesh that is not there (a run unpacked on another machine; `auvlab view`
  // refuses it), a summary that is not JSON, an episode row with a field that is not a number.
  std::tie(rc, out) = runAuvlab("report " + b.string());
  ASSERT_EQ(rc, 0) << out;
  const std::string report_before = readFile((b / "report" / "report.md").string());
  const fs::path cell = b / "cells/s9/greedy/seed-1/eval";
  const auto expectRefused = [&](const fs::path& record, const std::string& from, const std::string& to,
                                 const std::string& where, const std::string& what) {
    const std::string text = readFile(record.string());
    std::string changed = text;
    const std::size_t pos = changed.find(from);
    ASSERT_NE(pos, std::string::npos) << text;
    writeFile(record, changed.replace(pos, from.size(), to));
    const auto [code, said] = runAuvlab("report " + b.string());
    EXPECT_EQ(code, 2) << said;
    EXPECT_NE(said.find(record.string() + ":" + where), std::string::npos) << said;
    EXPECT_NE(said.find(what), std::string::npos) << said;
    EXPECT_EQ(said.find("internal error"), std::string::npos) << said;
    EXPECT_EQ(said.find("Traceback"), std::string::npos) << said;
    EXPECT_EQ(readFile((b / "report" / "report.md").string()), report_before);
    for (const auto& e : fs::directory_iterator(b))
      EXPECT_NE(e.path().filename().string().rfind(".report-", 0), 0u) << e.path();  // no half-written one
    writeFile(record, text);
  };
  expectRefused(cell / "config.yaml", "seabed_flat.obj", "seabed_gone.obj", "", "seabed_gone.obj");
  expectRefused(cell / "summary.json", "{", "{{", "1:2:", "not JSON");
  expectRefused(cell / "episodes.csv", "\n0,", "\n0,x", "2: return: ", "is not a number");
  std::tie(rc, out) = runAuvlab("report " + b.string());
  EXPECT_EQ(rc, 0) << out;  // the records restored, the report is written again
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

  // What the scene loader and the registry refuse about an entry's values, at the entry's line: a scene
  // override (the loader reads it as --set), an unknown agent or supervisor, a learner seed of the tuning
  // range, a stage budget the training does not reach.
  struct Entry {
    std::string scene_set, agent, where, message;
  };
  for (const Entry& c :
       {Entry{"{episode.max_step: 40}", "{name: greedy}", "e.yaml:4:", "episode.max_step = 40: "},
        Entry{"{episode.max_steps: -5}", "{name: greedy}", "e.yaml:4:", "episode.max_steps = -5: "},
        Entry{"{}", "{name: greedyy}", "e.yaml:6:", "unknown agent 'greedyy'"},
        Entry{"{}", "{name: greedy, supervisor: rrtconnectt}", "e.yaml:6:", "rrtconnectt"},
        Entry{"{}", "{name: dqn, params: {seed: 950000}}", "e.yaml:6:", "is in the tuning range"},
        Entry{"{}", "{name: dqn, params: {seed: 9e5}}", "e.yaml:6:", "is in the tuning range"},
        Entry{"{agent.params.warmup_steps: 10}", "{name: greedy}", "e.yaml:4:", "warmup_steps"}}) {
    const std::string file =
        writeFile(dir / "e.yaml", "train_seeds: [1]\neval_seed: 700001\nscenes:\n  - {file: " + scene +
                                      ", set: " + c.scene_set + "}\nagents:\n  - " + c.agent + "\n");
    std::tie(rc, out) = runAuvlab("experiment " + file + " --check");
    EXPECT_EQ(rc, 2) << c.scene_set << c.agent << out;
    EXPECT_NE(out.find(c.where), std::string::npos) << c.scene_set << c.agent << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.scene_set << c.agent << out;
  }
  const std::string late = writeFile(dir / "late.yaml",
                                     "seeds: [1]\ntrain_episodes: 6\neval_at: [3, 10]\nscenes:\n"
                                     "  - {file: " +
                                         scene + "}\nagents:\n  - {name: greedy}\n");
  std::tie(rc, out) = runAuvlab("experiment " + late + " --check");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("late.yaml:3:"), std::string::npos) << out;
  EXPECT_NE(out.find("budget 10 is not below any training budget (train_episodes 6"), std::string::npos)
      << out;
  // A stage below an agent's own larger budget is that agent's: not refused.
  const std::string own = writeFile(dir / "own.yaml",
                                    "seeds: [1]\ntrain_episodes: 4\neval_at: [2, 6]\nscenes:\n"
                                    "  - {file: " +
                                        scene +
                                        "}\nagents:\n  - {name: dqn, "
                                        "train_episodes: 8}\n  - {name: greedy}\n");
  std::tie(rc, out) = runAuvlab("experiment " + own + " --check");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("at 2, 6 and 8 episodes"), std::string::npos) << out;

  // A seed given twice (two cells of one id) or past what a double holds exactly (read as another).
  struct Seeds {
    std::string text, where, message;
  };
  for (const Seeds& c :
       {Seeds{"train_seeds: [1, 1]", "s.yaml:1:", "is given twice"},
        Seeds{"train_seeds: [9007199254740993]", "s.yaml:1:", "not read exactly"},
        Seeds{"train_seeds: [1]\neval_seed: 17999999999999999999", "s.yaml:2:", "not read exactly"}}) {
    const std::string seeds_file = writeFile(
        dir / "s.yaml", c.text + "\nscenes:\n  - {file: " + scene + "}\nagents:\n  - {name: greedy}\n");
    std::tie(rc, out) = runAuvlab("experiment " + seeds_file + " --check");
    EXPECT_EQ(rc, 2) << c.text << out;
    EXPECT_NE(out.find(c.where), std::string::npos) << c.text << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.text << out;
  }
  // A damaged record is bad input naming it, not an internal error.
  const std::string good = writeFile(dir / "g.yaml",
                                     "name: g\ndescription: d\nseeds: [1]\neval_episodes: 1\n"
                                     "scenes:\n  - {file: " +
                                         scene +
                                         ", label: s, set: {episode.max_steps: 20}}\n"
                                         "agents:\n  - {name: greedy}\n");
  std::tie(rc, out) = runAuvlab("experiment " + good + " --out " + (dir / "g").string() + " --quiet");
  ASSERT_EQ(rc, 0) << out;
  const std::string grid = readFile((dir / "g" / "experiment.json").string());
  // Of the right syntax but another shape, too: a cell without its id, a number where text was written.
  const auto edited = [&](const std::string& from, const std::string& to) {
    const auto at = grid.find(from);
    if (at == std::string::npos) ADD_FAILURE() << "experiment.json holds no " << from << ":\n" << grid;
    return at == std::string::npos ? grid : grid.substr(0, at) + to + grid.substr(at + from.size());
  };
  for (const auto& [file, text] : {std::pair<std::string, std::string>{"experiment.json", "{\"cells\": 5}"},
                                   {"experiment.json", "{\"cel"},
                                   {"experiment.json", edited("\"id\":", "\"idx\":")},
                                   {"experiment.json", edited("\"dir\": \"", "\"dir\": 7, \"was\": \"")},
                                   {"slurm/submissions.json", "[{\"array_job\": 12}]"},
                                   {"slurm/submissions.json", "[{\"cells\": []}]"}}) {
    writeFile(dir / "g" / "experiment.json", grid);
    fs::remove_all(dir / "g" / "slurm");
    fs::create_directories(dir / "g" / "slurm");
    writeFile(dir / "g" / file, text);
    std::tie(rc, out) = runAuvlab("experiment " + (dir / "g").string() + " --status");
    EXPECT_EQ(rc, 2) << text << out;
    EXPECT_NE(out.find((dir / "g" / file).string()), std::string::npos) << text << out;
  }
  fs::remove_all(dir);
}

// --check needs no --out: cell ids do not depend on the directory.
TEST(Experiment, ShippedExperimentFilesValidate) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(sourcePath("experiments"))) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    auto [rc, out] = runAuvlab("experiment " + e.path().string() + " --check");
    EXPECT_EQ(rc, 0) << e.path() << "\n" << out;
    EXPECT_NE(out.find(e.path().string() + ": ok ("), std::string::npos) << out;
  }
  EXPECT_GE(files, 3);  // demo, paper, paper-small
}

// A stream of SIGTERM rather than one: further stop signals change nothing (stop_signal.h), and a
// signal handled on a thread inside oneDNN 2.6's JIT GEMM corrupted the heap (in 8 of 10 such runs
// before the signals got a thread of their own; one signal did it in about 1 run of 20).
TEST(Experiment, SigtermStopsTrainingAtACheckpointAndResumeEqualsAnUninterruptedRun) {
  const fs::path dir = tempDir("train-sigterm");
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  const std::string args = "train " + scene +
                           " --agent dhea_mecd --episodes 24 --seed 3 --checkpoint-every 10 --quiet"
                           " --set episode.max_steps=40 --set agent.params.warmup_steps=40"
                           " --set agent.params.batch_size=16 --out ";
  auto [rc, out] = runAuvlab(args + (dir / "whole").string());
  ASSERT_EQ(rc, 0) << out;

  const fs::path cut = dir / "cut";
  const pid_t pid = startAuvlab(args + cut.string(), (dir / "cut.log").string());
  ASSERT_TRUE(waitUntil([&] { return csvRows(cut / "episodes.csv") >= 3; }, 120));
  EXPECT_EQ(signalUntilExit(pid, SIGTERM, 100), 5)
      << readFile((dir / "cut.log").string());  // kExitInterrupted
  const int rows = csvRows(cut / "episodes.csv");
  ASSERT_LT(rows, 24) << "training ended before the signal";
  // The stop wrote a checkpoint at the episode it stopped after, between the periodic ones.
  char name[32];
  std::snprintf(name, sizeof name, "ckpt-%06d", rows);
  EXPECT_EQ(readFile((cut / "checkpoints" / "latest").string()), name);
  EXPECT_NE(readFile((dir / "cut.log").string()).find("--resume continues"), std::string::npos);

  std::tie(rc, out) = runAuvlab(args + cut.string() + " --resume");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(readFile((cut / "episodes.csv").string()), readFile((dir / "whole" / "episodes.csv").string()));
  EXPECT_EQ(withoutTimings(nlohmann::json::parse(readFile((cut / "summary.json").string()))),
            withoutTimings(nlohmann::json::parse(readFile((dir / "whole" / "summary.json").string()))));
  fs::remove_all(dir);
}

TEST(Experiment, StatusNamesDoneFailedAndPendingCellsAndAFailedCellsLog) {
  const fs::path dir = tempDir("experiment-status");
  const std::string file = tinyExperiment(dir);
  const fs::path out_dir = dir / "x";
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + out_dir.string() + " --check");
  ASSERT_EQ(rc, 0) << out;
  std::tie(rc, out) = runAuvlab("experiment " + out_dir.string() + " --status");
  EXPECT_EQ(rc, 2) << out;  // no experiment.json yet
  EXPECT_NE(out.find("not an experiment directory"), std::string::npos) << out;

  // An unknown cell id is refused; later, a learner cell whose checkpoint is broken fails in its eval
  // stage (its training is finished and not started again; --checkpoint verifies it) and says where.
  const std::string cell_cmd = "experiment " + file + " --out " + out_dir.string() + " --cell ";
  std::tie(rc, out) = runAuvlab(cell_cmd + "nowhere/greedy/seed-1");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("no such cell"), std::string::npos) << out;
  // The grid is written by a backend run; an experiment with no cells run yet is all pending.
  std::tie(rc, out) =
      runAuvlab("experiment " + file + " --out " + out_dir.string() + " --backend slurm --dry-run");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_FALSE(fs::exists(out_dir / "experiment.json")) << "--dry-run wrote files";
  std::tie(rc, out) = runAuvlab("experiment " + file + " --out " + out_dir.string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  const fs::path learner = out_dir / "cells" / "s18" / "dhea_mecd" / "seed-1";
  const fs::path pending = out_dir / "cells" / "s9" / "greedy" / "seed-2";
  fs::remove(learner / "cell.json");
  fs::remove_all(learner / "eval");
  fs::remove_all(pending);
  const std::string latest = readFile((learner / "train" / "checkpoints" / "latest").string());
  writeFile(learner / "train" / "checkpoints" / latest / "manifest.json", "{}");
  std::tie(rc, out) = runAuvlab(cell_cmd + "s18/dhea_mecd/seed-1");
  EXPECT_EQ(rc, 4) << out;  // kExitCellsFailed
  const auto failed = nlohmann::json::parse(readFile((learner / "failed.json").string()));
  EXPECT_EQ(failed["stage"], "eval");
  EXPECT_EQ(failed["exit_code"], 2);

  std::tie(rc, out) = runAuvlab("experiment " + out_dir.string() + " --status --json");
  ASSERT_EQ(rc, 0) << out;
  const auto status = nlohmann::json::parse(out);
  EXPECT_EQ(status["counts"]["done"], 6);
  EXPECT_EQ(status["counts"]["failed"], 1);
  EXPECT_EQ(status["counts"]["pending"], 1);
  for (const auto& c : status["cells"]) {
    if (c["id"] == "s18/dhea_mecd/seed-1") {
      EXPECT_EQ(c["state"], "failed");
      EXPECT_NE(c["detail"].get<std::string>().find((learner / "log.txt").string()), std::string::npos) << c;
    }
    if (c["id"] == "s9/greedy/seed-2") {
      EXPECT_EQ(c["state"], "pending");
    }
  }
  std::tie(rc, out) = runAuvlab("experiment " + out_dir.string() + " --status");
  EXPECT_NE(out.find("8 cells: 6 done, 0 running, 0 queued, 1 pending, 1 failed"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Experiment, SlurmDryRunPrintsOneArrayOverTheUnfinishedCellsAndRefusesBadArguments) {
  const fs::path dir = tempDir("experiment-dry-run");
  const std::string file = tinyExperiment(dir);
  const fs::path out_dir = dir / "x";
  // Two greedy cells done; the dry run covers the other six.
  for (const char* id : {"s18/greedy/seed-1", "s9/greedy/seed-2"}) {
    auto [rc, out] = runAuvlab("experiment " + file + " --out " + out_dir.string() + " --cell " + id);
    ASSERT_EQ(rc, 0) << out;
  }
  const std::string submit = "experiment " + file + " --out " + out_dir.string() + " --backend slurm ";
  auto [rc, out] = runAuvlab(submit +
                             "--dry-run --max-parallel 2 --slurm-arg=--partition=debug "
                             "--slurm-arg=--time=01:00:00");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("#SBATCH --array=0-5%2\n"), std::string::npos) << out;
  EXPECT_NE(out.find("#SBATCH --signal=B:TERM@120\n#SBATCH --requeue\n#SBATCH --partition=debug\n"
                     "#SBATCH --time=01:00:00\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("cells=(\n  's18/dhea_mecd/seed-1'\n  's18/dhea_mecd/seed-2'\n  's18/greedy/seed-2'\n"
                     "  's9/dhea_mecd/seed-1'\n  's9/dhea_mecd/seed-2'\n  's9/greedy/seed-1'\n)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("'--cell' \"${cells[$SLURM_ARRAY_TASK_ID]}\""), std::string::npos) << out;
  EXPECT_NE(out.find("sbatch --parsable --dependency=afterany:<array job id>"), std::string::npos) << out;
  EXPECT_NE(out.find("'report' '" + fs::absolute(out_dir).string() + "'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_dir / "slurm")) << "--dry-run wrote files";

  std::tie(rc, out) = runAuvlab(submit + "--dry-run --slurm-arg=partition=debug");
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--slurm-arg 'partition=debug'"), std::string::npos) << out;
  // The options the backend sets (the array, the tasks' logs) are its own, abbreviated or short as well.
  for (const char* own :
       {"--array=0-1", "--arr=0-1", "-a0-1", "--output=/tmp/x", "-o/tmp/x", "--open-mode=truncate"}) {
    std::tie(rc, out) = runAuvlab(submit + "--dry-run --slurm-arg=" + own);
    EXPECT_EQ(rc, 2) << own << "\n" << out;
    EXPECT_NE(out.find("is the backend's own"), std::string::npos) << own << "\n" << out;
  }
  std::tie(rc, out) = runAuvlab(submit + "--dry-run --slurm-arg=-Ha0-3");  // getopt: -H -a 0-3
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("-H takes no value"), std::string::npos) << out;
  std::tie(rc, out) = runAuvlab(submit + "--dry-run --max-parallel -1");
  EXPECT_EQ(rc, 2) << out;
  fs::remove_all(dir);
}

TEST(Experiment, ALearnerEvaluatedUnderTheSupervisorSharesTheTrainingOfTheSameLearnerAlone) {
  // The same learner, parameters and seed twice, once evaluated under the supervisor: one training.
  const fs::path dir = tempDir("experiment-shared");
  const std::string learner = kTinyLearner;
  const std::string file =
      gridFile(dir, "[1]", false,
               "  - " + learner + "\n  - {label: dhea_sup, supervisor: rrtconnect, " + learner.substr(1) +
                   "\n  - {label: dhea_other, name: dhea_mecd, params: {warmup_steps: 40, batch_size: 8, "
                   "buffer_size: 2000}}\n");
  const fs::path out_dir = dir / "x";
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + out_dir.string() + " --check");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("s18/dhea_mecd/seed-1  train 4 (seed 1) + eval 3 (seed 100001)\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("s18/dhea_sup/seed-1  eval 3 (seed 100001) (the training of s18/dhea_mecd/seed-1)\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("s18/dhea_other/seed-1  train 4 (seed 1) + eval 3 (seed 100001)\n"), std::string::npos)
      << out;

  // Both cells started at once, as two Slurm tasks would be: one trains, the other waits for it.
  const std::string cell = binaryPath("bin/auvlab") + " experiment " + file + " --out " + out_dir.string() +
                           " --quiet --cell s18/";
  const fs::path sup_log = dir / "sup.log";
  ASSERT_EQ(std::system((cell + "dhea_sup/seed-1 > " + sup_log.string() + " 2>&1 & " + cell +
                         "dhea_mecd/seed-1 > " + (dir / "own.log").string() + " 2>&1; wait $!")
                            .c_str()),
            0)
      << readFile(sup_log.string());
  const fs::path cells = out_dir / "cells" / "s18";
  for (const char* agent : {"dhea_mecd", "dhea_sup"})
    EXPECT_TRUE(fs::exists(cells / agent / "seed-1" / "cell.json")) << agent;
  EXPECT_TRUE(fs::is_symlink(cells / "dhea_sup" / "seed-1" / "train"));
  EXPECT_EQ(fs::read_symlink(cells / "dhea_sup" / "seed-1" / "train"),
            fs::path("../../dhea_mecd/seed-1/train"));
  EXPECT_EQ(readFile((cells / "dhea_mecd" / "seed-1" / "train" / "episodes.csv").string()).size(),
            readFile((cells / "dhea_sup" / "seed-1" / "train" / "episodes.csv").string()).size());
  const auto rows = [](const std::string& text) { return std::count(text.begin(), text.end(), '\n') - 1; };
  EXPECT_EQ(rows(readFile((cells / "dhea_mecd" / "seed-1" / "train" / "episodes.csv").string())), 4)
      << "trained once, to its budget";
  const auto record = nlohmann::json::parse(readFile((cells / "dhea_sup" / "seed-1" / "cell.json").string()));
  EXPECT_EQ(record["trains_with"], "s18/dhea_mecd/seed-1");
  EXPECT_EQ(record["train_summary"]["episodes"], 4);
  // The supervised cell evaluated the shared training's checkpoint, with the supervisor on.
  const std::string sup_eval = readFile((cells / "dhea_sup" / "seed-1" / "eval" / "config.yaml").string());
  const auto at = sup_eval.find("  checkpoint: ");
  ASSERT_NE(at, std::string::npos) << sup_eval;
  const std::string checkpoint = sup_eval.substr(at + 14, sup_eval.find('\n', at) - at - 14);
  EXPECT_EQ(fs::canonical(checkpoint).parent_path().parent_path(),
            fs::canonical(cells / "dhea_mecd" / "seed-1" / "train"));
  EXPECT_NE(sup_eval.find("  supervisor: rrtconnect\n"), std::string::npos) << sup_eval;
  EXPECT_EQ(readFile((cells / "dhea_mecd" / "seed-1" / "eval" / "config.yaml").string())
                .find("  supervisor: rrtconnect\n"),
            std::string::npos);

  // The whole grid afterwards: the third cell (other parameters) trains its own; the report reads all.
  std::tie(rc, out) = runAuvlab("experiment " + file + " --out " + out_dir.string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_FALSE(fs::is_symlink(cells / "dhea_other" / "seed-1" / "train"));
  // The grid names the supervisor of the cell that has one (the report tells the variants apart by it).
  for (const auto& c : nlohmann::json::parse(readFile((out_dir / "experiment.json").string()))["cells"])
    EXPECT_EQ(c.value("supervisor", ""), c["agent"] == "dhea_sup" ? "rrtconnect" : "") << c["id"];
  EXPECT_EQ(rows(readFile((cells / "dhea_other" / "seed-1" / "train" / "episodes.csv").string())), 4);
  std::tie(rc, out) = runAuvlab("report " + out_dir.string());
  ASSERT_EQ(rc, 0) << out;
  const std::string table = readFile((out_dir / "report" / "cells.csv").string());
  EXPECT_NE(table.find("s18,dhea_sup,1,"), std::string::npos) << table;
  // The shared training counts once, in its owner's row: the supervised cell's steps are none of it.
  const fs::path csv = out_dir / "report" / "cells.csv";
  const auto agents = csvColumn(csv, "agent"), steps = csvColumn(csv, "train_env_steps");
  const auto shares = csvColumn(csv, "trains_with");
  ASSERT_EQ(agents.size(), 3u) << table;
  ASSERT_EQ(steps.size(), 3u) << table;
  ASSERT_EQ(shares.size(), 3u) << table;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    EXPECT_EQ(steps[i] == "0", agents[i] == "dhea_sup") << table;
    EXPECT_EQ(shares[i], agents[i] == "dhea_sup" ? "s18/dhea_mecd/seed-1" : "") << table;
  }
  fs::remove_all(dir);
}

TEST(Experiment, ACellSharingAFinishedTrainingIsEvaluatedBeforeTheCellsAfterIt) {
  // Listed last, the supervised cell has only its evaluation left once the training it shares is
  // done: the local scheduler runs it next, before the greedy cell listed before it.
  const fs::path dir = tempDir("experiment-order");
  const std::string learner = kTinyLearner;
  const std::string file = gridFile(dir, "[1]", false,
                                    "  - " + learner +
                                        "\n  - {name: greedy}\n  - {label: dhea_sup, supervisor: "
                                        "rrtconnect, " +
                                        learner.substr(1) + "\n");
  const fs::path out_dir = dir / "x";
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + out_dir.string() + " --jobs 1 --quiet");
  ASSERT_EQ(rc, 0) << out;
  const fs::path cells = out_dir / "cells" / "s18";
  const auto finished = [&](const char* agent) {
    return fs::last_write_time(cells / agent / "seed-1" / "cell.json");
  };
  EXPECT_LT(finished("dhea_mecd"), finished("dhea_sup"));
  EXPECT_LT(finished("dhea_sup"), finished("greedy"));
  fs::remove_all(dir);
}

TEST(Experiment, APackedExperimentContinuesElsewhereAsTheOriginalDoes) {
  // scripts/pack-experiment.py keeps a run's results without its checkpoints, except the newest of a
  // finished training that an unfinished cell still evaluates. Packed with only the first cell done,
  // unpacked in another directory and continued, the grid ends as the original continued in place does.
  const fs::path dir = tempDir("experiment-pack");
  const std::string learner = kTinyLearner;
  const std::string file = gridFile(dir, "[1]", false,
                                    "  - " + learner + "\n  - {label: dhea_sup, supervisor: rrtconnect, " +
                                        learner.substr(1) + "\n  - {name: greedy}\n");
  const fs::path a = dir / "a", b = dir / "b";
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + a.string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  for (const char* agent : {"dhea_sup", "greedy"}) fs::remove_all(a / "cells" / "s18" / agent);
  const fs::path archive = dir / "a.tar.xz";
  ASSERT_EQ(std::system(("python3 " + sourcePath("scripts/pack-experiment.py") + " " + a.string() + " " +
                         archive.string() + " > /dev/null")
                            .c_str()),
            0);
  fs::create_directories(b);
  ASSERT_EQ(std::system(("tar -xJf " + archive.string() + " -C " + b.string()).c_str()), 0);
  fs::rename(b / "a", b / "run");
  const fs::path packed = b / "run" / "cells" / "s18" / "dhea_mecd" / "seed-1" / "train" / "checkpoints";
  int kept = 0;
  for (const auto& e : fs::directory_iterator(packed)) kept += e.is_directory();
  EXPECT_EQ(kept, 1) << "only the newest checkpoint, which dhea_sup evaluates";
  EXPECT_FALSE(fs::exists(packed.parent_path() / ".lock"));

  for (const fs::path& root : {a, b / "run"}) {
    std::tie(rc, out) = runAuvlab("experiment " + file + " --out " + root.string() + " --jobs 2 --quiet");
    ASSERT_EQ(rc, 0) << root << out;
    EXPECT_EQ(doneCells(root), 3) << root;
  }
  const auto files = episodeFiles(a);
  EXPECT_EQ(files.size(), 4u);  // dhea_mecd train + eval, dhea_sup eval (its train is a link), greedy eval
  EXPECT_EQ(files, episodeFiles(b / "run"));
  for (const auto& f : files) EXPECT_EQ(readFile((a / f).string()), readFile((b / "run" / f).string())) << f;

  // A copy holding the supervised cell's link to a training that is not there (copied without its
  // owner): the supervised cell, started first (as a Slurm task may be), runs the shared training
  // through the link, and the grid ends as before.
  const fs::path c = b / "run" / "cells" / "s18";
  fs::remove_all(c / "dhea_mecd");
  for (const char* part : {"cell.json", "eval"}) fs::remove_all(c / "dhea_sup" / "seed-1" / part);
  ASSERT_TRUE(fs::is_symlink(c / "dhea_sup" / "seed-1" / "train"));
  std::tie(rc, out) = runAuvlab("experiment " + file + " --out " + (b / "run").string() +
                                " --quiet --cell s18/dhea_sup/seed-1");
  ASSERT_EQ(rc, 0) << out;
  std::tie(rc, out) =
      runAuvlab("experiment " + file + " --out " + (b / "run").string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  for (const auto& f : files) EXPECT_EQ(readFile((a / f).string()), readFile((b / "run" / f).string())) << f;
  fs::remove_all(dir);
}

TEST(Experiment, LabelsThatCannotNameAFolderAreRefusedAtTheirLine) {
  const fs::path dir = tempDir("experiment-labels");
  const std::string head = "seeds: [1]\nscenes:\n  - file: " + sourcePath("scenes/learning_basic.yaml") +
                           "\nagents:\n  - name: greedy\n";
  struct Case {
    std::string agent, where, message;
  };
  const Case cases[] = {
      {"    label: \"a/b\"\n", "l.yaml:6:", "is not 1 to 100 letters"},
      {"    label: " + std::string(101, 'x') + "\n", "l.yaml:6:", "is not 1 to 100 letters"},
      {"  - name: greedy\n", "l.yaml:6:", "label 'greedy' is used twice"},
      {"    train_episodes: 0\n", "l.yaml:6:", "must be at least 1 (or -1: the experiment's)"},
  };
  for (const auto& c : cases) {
    const std::string file = writeFile(dir / "l.yaml", head + c.agent);
    auto [rc, out] = runAuvlab("experiment " + file + " --out " + (dir / "o").string() + " --check");
    EXPECT_EQ(rc, 2) << c.agent << out;
    EXPECT_NE(out.find(c.where), std::string::npos) << c.agent << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.agent << out;
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
  fs::remove_all(dir);
}

namespace {
/// A grid of one learner trained `train_episodes` (long enough to be stopped mid-way) and greedy.
std::string stoppableGrid(const fs::path& dir, int train_episodes) {
  return gridFile(
      dir, "[1]", false,
      "  - {name: dhea_mecd, train_episodes: " + std::to_string(train_episodes) +
          ", params: {warmup_steps: 40, batch_size: 16, buffer_size: 2000}}\n  - {name: greedy}\n");
}

/// Whether any process holds a cell directory of the grid in `root` (a cell still running).
bool anyCellHeld(const fs::path& root) {
  for (const char* agent : {"dhea_mecd", "greedy"})
    if (auvlab::RunDirectoryLock::holder(root / "cells" / "s18" / agent / "seed-1") != 0) return true;
  return false;
}

/// Starts `experiment FILE --out ROOT --jobs 2`, lets its learner train a few episodes, then ends the
/// grid's own process with `sig` (its cells get nothing from the sender); returns that process's exit.
int stopGridWith(const std::string& file, const fs::path& root, int sig, const fs::path& log) {
  const pid_t pid =
      startAuvlab("experiment " + file + " --out " + root.string() + " --jobs 2 --quiet", log.string());
  const fs::path train = root / "cells" / "s18" / "dhea_mecd" / "seed-1" / "train" / "episodes.csv";
  EXPECT_TRUE(waitUntil([&] { return csvRows(train) >= 2; }, 120)) << readFile(log.string());
  ::kill(pid, sig);
  return waitExit(pid);
}

/// The same command finishes the interrupted grid in `cut` as the uninterrupted run in `whole` did, and
/// the interruption had stopped the learner's training at a safe point (a checkpoint) before its end.
void expectResumedAfterAStop(const std::string& file, const fs::path& whole, const fs::path& cut) {
  auto [rc, out] = runAuvlab("experiment " + file + " --out " + cut.string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  const std::string log = readFile((cut / "cells" / "s18" / "dhea_mecd" / "seed-1" / "log.txt").string());
  const auto stopped = log.find("training stopped by a signal after episode ");
  ASSERT_NE(stopped, std::string::npos) << "the training was not stopped:\n" << log;
  EXPECT_LT(std::stoi(log.substr(stopped + 43)), 60) << log;
  EXPECT_NE(log.find("from checkpoint"), std::string::npos) << log;
  EXPECT_EQ(doneCells(cut), 2);
  const auto files = episodeFiles(whole);
  EXPECT_EQ(files.size(), 3u);  // the learner's train and eval, greedy's eval
  EXPECT_EQ(files, episodeFiles(cut));
  for (const auto& f : files) EXPECT_EQ(readFile((whole / f).string()), readFile((cut / f).string())) << f;
}
}  // namespace

// SIGHUP (a closed terminal, a dropped ssh session) is a stop signal like SIGTERM: the grid passes it on
// to its cells, each stops at a safe point, the grid exits with 5 and the same command resumes it.
TEST(Experiment, SighupStopsTheGridsCellsAtASafePointAndTheSameCommandResumes) {
  const fs::path dir = tempDir("experiment-sighup");
  const std::string file = stoppableGrid(dir, 60);
  auto [rc, out] =
      runAuvlab("experiment " + file + " --out " + (dir / "whole").string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  std::signal(SIGHUP, SIG_DFL);  // as from a terminal, also when this test runs under nohup
  EXPECT_EQ(stopGridWith(file, dir / "cut", SIGHUP, dir / "cut.log"), 5)
      << readFile((dir / "cut.log").string());
  EXPECT_FALSE(anyCellHeld(dir / "cut")) << "the grid ended before its cells";
  expectResumedAfterAStop(file, dir / "whole", dir / "cut");
  fs::remove_all(dir);
}

// A grid's process ended outright (SIGKILL here; SIGQUIT, or SIGPIPE from a closed output, end it the
// same way): its cells are told to stop by the kernel (PR_SET_PDEATHSIG) and stop at a safe point
// rather than run on holding their directories; the same command, started at once, waits for any still
// stopping and resumes.
TEST(Experiment, AGridKilledOutrightStopsItsCellsAtASafePointAndTheSameCommandResumes) {
  const fs::path dir = tempDir("experiment-killed");
  const std::string file = stoppableGrid(dir, 60);
  auto [rc, out] =
      runAuvlab("experiment " + file + " --out " + (dir / "whole").string() + " --jobs 2 --quiet");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(stopGridWith(file, dir / "cut", SIGKILL, dir / "cut.log"), -SIGKILL);
  expectResumedAfterAStop(file, dir / "whole", dir / "cut");
  fs::remove_all(dir);
}

// One experiment per directory: a grid run into a directory that holds another grid (another file, or
// the same file changed) is refused with exit 2 naming the directory and what differs, by every way in
// (the local backend, a Slurm dry run, --check), and the directory is left as it was; the same grid
// resumes, also from a copy of its file elsewhere and with only its description changed.
TEST(Experiment, AGridIntoTheDirectoryOfAnotherGridIsRefusedNamingWhatDiffers) {
  const fs::path dir = tempDir("experiment-owner");
  const std::string scene = sourcePath("scenes/learning_basic.yaml");
  const auto grid = [&](const std::string& name, const std::string& seeds, const std::string& agent) {
    return "name: " + name + "\ndescription: d\nseeds: " + seeds +
           "\neval_episodes: 1\nscenes:\n  - {file: " + scene +
           ", label: s18, set: {episode.max_steps: 20}}\nagents:\n  - " + agent + "\n";
  };
  const std::string greedy = "{name: greedy}";
  fs::create_directories(dir / "a");
  const std::string file = writeFile(dir / "a" / "grid.yaml", grid("g", "[1]", greedy));
  const fs::path out = dir / "out";
  int rc = 0;
  std::string said;  // not a structured binding: the lambda below captures both (clang 14)
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  ASSERT_EQ(rc, 0) << said;
  const std::string record = readFile((out / "experiment.json").string());

  const auto refused = [&](const std::string& text, const std::string& difference) {
    const std::string other = writeFile(dir / "other.yaml", text);
    for (const std::string how : {" --quiet", " --backend slurm --dry-run", " --check"}) {
      std::tie(rc, said) = runAuvlab("experiment " + other + " --out " + out.string() + how);
      EXPECT_EQ(rc, 2) << how << said;
      EXPECT_NE(said.find(out.string() + ": holds the grid of another experiment (" + file + ")"),
                std::string::npos)
          << said;
      EXPECT_NE(said.find(difference), std::string::npos) << how << said;
    }
    EXPECT_EQ(readFile((out / "experiment.json").string()), record);
  };
  refused(grid("g", "[1, 2]", greedy), "seeds: [1] in the directory, [1,2] in the file");
  refused(grid("g", "[1, 2]", greedy), "cell s18/greedy/seed-2 is in the file's grid only");
  refused(grid("h", "[1]", greedy), "name: \"g\" in the directory, \"h\" in the file");
  refused(grid("g", "[1]", "{name: greedy, supervisor: rrtconnect}"),
          "cell s18/greedy/seed-1 supervisor: \"\" in the directory, \"rrtconnect\" in the file");
  refused(
      grid("g", "[1]", "{name: random, label: greedy}"),
      "cell s18/greedy/seed-1 overrides: [\"agent.name=greedy\"] in the directory, [\"agent.name=random\"");
  std::string set_changed = grid("g", "[1]", greedy);
  set_changed.replace(set_changed.find("max_steps: 20"), 13, "max_steps: 30");
  refused(set_changed,
          "cell s18/greedy/seed-1 overrides: [\"episode.max_steps=20\"] in the directory, "
          "[\"episode.max_steps=30\"] in the file");

  // The same grid from a copy of the file (the scene given by the same absolute path, the description
  // changed) resumes: nothing to run.
  fs::create_directories(dir / "b");
  std::string copy = grid("g", "[1]", greedy);
  copy.replace(copy.find("description: d"), 14, "description: e");
  const std::string same = writeFile(dir / "b" / "grid.yaml", copy);
  std::tie(rc, said) = runAuvlab("experiment " + same + " --out " + out.string() + " --quiet");
  EXPECT_EQ(rc, 0) << said;
  EXPECT_NE(readFile((out / "experiment.json").string()).find("\"description\": \"e\""), std::string::npos);

  // A record that is not a grid leaves the directory's experiment unknown: refused, naming the record.
  writeFile(out / "experiment.json", "[1]");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find((out / "experiment.json").string() + ": not a grid"), std::string::npos) << said;
  fs::remove_all(dir);
}

// One process per grid directory: while a grid runs, a second `auvlab experiment` on the directory (the
// same file, or a Slurm submission) is refused with exit 2 naming the directory and the first's pid,
// and changes nothing.
TEST(Experiment, ASecondProcessOnARunningGridsDirectoryIsRefusedNamingTheFirst) {
  const fs::path dir = tempDir("experiment-second");
  const std::string file = stoppableGrid(dir, 1000);  // runs well past the refusals; stopped after them
  const fs::path out = dir / "out";
  const pid_t pid = startAuvlab("experiment " + file + " --out " + out.string() + " --jobs 2 --quiet",
                                (dir / "first.log").string());
  ASSERT_TRUE(waitUntil([&] { return auvlab::RunDirectoryLock::holder(out) == pid; }, 60));
  const std::string record = readFile((out / "experiment.json").string());
  for (const std::string how : {" --jobs 2 --quiet", " --backend slurm"}) {
    auto [rc, said] = runAuvlab("experiment " + file + " --out " + out.string() + how);
    EXPECT_EQ(rc, 2) << how << said;
    EXPECT_NE(said.find(out.string() + ": the run directory is in use by another auvlab process (pid " +
                        std::to_string(pid) + ")"),
              std::string::npos)
        << said;
  }
  EXPECT_FALSE(fs::exists(out / "slurm"));
  EXPECT_EQ(readFile((out / "experiment.json").string()), record);
  ::kill(pid, SIGTERM);
  EXPECT_EQ(waitExit(pid), 5) << "the first grid ended before the refusals: "
                              << readFile((dir / "first.log").string());
  fs::remove_all(dir);
}

TEST(Experiment, SeedsHaveRolesAndAGridOnTheTuningSeedsOrItsOwnTrainingEpisodesIsRefused) {
  // Seeds by role (app/seed_roles.h): a reported grid never trains or evaluates on the seeds tuning
  // and probing use, nor evaluates on its own training episodes. Each refusal names the key's line.
  const auto dir = tempDir("exp-seed-roles");
  struct Case {
    std::string seeds, message;
  };
  const Case cases[] = {
      {"train_seeds: [1, 900001]\neval_seed: 700001",
       "training seed 900001 is in the tuning range [900000, 999999]"},
      {"train_seeds: [1, 2]\neval_seed: 990001",
       "evaluation seed 990001 overlaps the tuning range [900000, 999999]"},
      {"seeds: [890001]", "evaluation seed 990001 overlaps the tuning range"},  // the legacy rule: S + 100000
      {"train_seeds: [1, 2]\neval_seed: 2", "the evaluation seed equals training seed 2"},
      {"seeds: [1]\neval_seed: 700001", "eval_seed' goes with train_seeds"},
      {"seeds: [1]\ntrain_seeds: [2]\neval_seed: 700001", "give the training seeds once"},
      {"train_seeds: [1]\neval_seed: 700001\neval_at: [3, 2]", "budgets must be ascending"},
  };
  for (const auto& c : cases) {
    const std::string file = gridFile(dir, "[1]", false, "  - {name: greedy}\n");
    std::string text = readFile(file);
    text.replace(text.find("seeds: [1]"), 10, c.seeds);
    writeFile(file, text);
    const auto [code, output] = runAuvlab("experiment " + file + " --check");
    EXPECT_EQ(code, 2) << c.seeds << ": " << output;
    EXPECT_NE(output.find(file + ":"), std::string::npos) << "the file and line are named: " << output;
    EXPECT_NE(output.find(c.message), std::string::npos) << c.seeds << ": " << output;
  }
}

TEST(Experiment, StageEvaluationsComeFromTheTrainingsPinnedCheckpointsOnTheHeldOutEpisodes) {
  // eval_at: the learner is evaluated at 2 training episodes as well as at its full 4, on the same
  // held-out evaluation seed as every other cell, from the checkpoint `train --checkpoint-at` pinned.
  const auto dir = tempDir("exp-stages");
  const std::string file =
      gridFile(dir, "[1]", false, std::string("  - ") + kTinyLearner + "\n  - {name: greedy}\n");
  std::string text = readFile(file);
  text.replace(text.find("seeds: [1]"), 10, "train_seeds: [3]\neval_seed: 700001\neval_at: [2]");
  writeFile(file, text);
  const fs::path out = dir / "out";
  auto [code, output] = runAuvlab("experiment " + file + " --out " + out.string() + " --jobs 2 --quiet");
  ASSERT_EQ(code, 0) << output;
  const fs::path cell = out / "cells" / "s18" / "dhea_mecd" / "seed-3";
  ASSERT_TRUE(fs::exists(cell / "eval-2" / "episodes.csv"));
  EXPECT_TRUE(fs::exists(cell / "train" / "checkpoints" / "ckpt-000002" / "manifest.json"))
      << "the stage's checkpoint is kept (--checkpoint-at)";
  EXPECT_NE(readFile((cell / "eval-2" / "config.yaml").string()).find("ckpt-000002"), std::string::npos);
  for (const auto* stage : {"eval", "eval-2"})
    EXPECT_NE(readFile((cell / stage / "config.yaml").string()).find("seed: 700001"), std::string::npos)
        << stage;
  EXPECT_NE(readFile((out / "cells" / "s18" / "greedy" / "seed-3" / "eval" / "config.yaml").string())
                .find("seed: 700001"),
            std::string::npos)
      << "every cell on the same evaluation episodes";
  // The stage equals that checkpoint evaluated by hand, and is recorded in cell.json.
  std::tie(code, output) =
      runAuvlab("run " + sourcePath("scenes/learning_basic.yaml") + " --checkpoint " +
                (cell / "train" / "checkpoints" / "ckpt-000002").string() +
                " --episodes 3 --seed 700001 --set episode.max_steps=40 --set agent.params.warmup_steps=40 "
                "--set agent.params.batch_size=16 --set agent.params.buffer_size=2000 --quiet --out " +
                (dir / "by-hand").string());
  ASSERT_EQ(code, 0) << output;
  EXPECT_EQ(readFile((cell / "eval-2" / "episodes.csv").string()),
            readFile((dir / "by-hand" / "episodes.csv").string()));
  const auto record = nlohmann::json::parse(readFile((cell / "cell.json").string()));
  EXPECT_EQ(record["eval_seed"], 700001);
  EXPECT_EQ(record["stage_summaries"]["2"]["episodes"], 3);
  // A stage cut short resumes to the same rows.
  const std::string rows = readFile((cell / "eval-2" / "episodes.csv").string());
  fs::remove(cell / "cell.json");
  writeFile(cell / "eval-2" / "episodes.csv", rows.substr(0, rows.find('\n', rows.find('\n') + 1) + 1));
  std::tie(code, output) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  ASSERT_EQ(code, 0) << output;
  EXPECT_EQ(readFile((cell / "eval-2" / "episodes.csv").string()), rows);
}

TEST(Experiment, DryRunEstimatesTheCoreHoursFromRatesTheMeasureCommandWrote) {
  const auto dir = tempDir("exp-cost");
  const std::string file =
      gridFile(dir, "[1, 2]", false, std::string("  - ") + kTinyLearner + "\n  - {name: greedy}\n");
  const std::string rates = (dir / "rates.json").string();
  auto [code, output] = runAuvlab("experiment " + file + " --dry-run");
  EXPECT_EQ(code, 2) << "no rates measured yet: " << output;
  EXPECT_NE(output.find(rates + ": no measured rates"), std::string::npos) << output;
  // The probes' runs go into a scratch folder, not into a grid's directory.
  fs::create_directories(dir / "grid");
  writeFile(dir / "grid" / "experiment.json", "{}\n");
  std::tie(code, output) =
      runAuvlab("experiment " + file + " --measure-rates --rate-episodes 2 --out " + (dir / "grid").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("--out is a grid's directory"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir / "grid" / "rates"));
  std::tie(code, output) =
      runAuvlab("experiment " + file + " --measure-rates --rate-episodes 2 --out " + (dir / "work").string());
  ASSERT_EQ(code, 0) << output;
  auto measured = nlohmann::json::parse(readFile(rates));
  ASSERT_TRUE(measured["rates"].contains("greedy/18")) << measured.dump();
  ASSERT_TRUE(measured["rates"].contains("dhea_mecd{batch_size=16,buffer_size=2000,warmup_steps=40}/18"))
      << measured.dump();
  // Rates set by hand: 40 steps per episode (the scene's limit) at 100 / 1,000 steps per second.
  for (auto& [key, r] : measured["rates"].items()) {
    r["train_fraction"] = 1.0;
    r["eval_fraction"] = 1.0;
    r["train_steps_per_s"] = 100.0;
    r["eval_steps_per_s"] = 1000.0;
  }
  // A rates file of the right syntax but another shape is bad input naming it.
  for (const char* entry : {"5", "{\"eval_steps_per_s\": \"fast\"}"}) {
    writeFile(rates, "{\"format\": \"auvlab-rates\", \"version\": 1, \"rates\": {\"greedy/18\": " +
                         std::string(entry) + "}}");
    std::tie(code, output) = runAuvlab("experiment " + file + " --dry-run");
    EXPECT_EQ(code, 2) << entry << output;
    EXPECT_NE(output.find(rates + ": rates.greedy/18: not a rate entry"), std::string::npos) << output;
  }
  writeFile(rates, measured.dump(2));
  std::tie(code, output) = runAuvlab("experiment " + file + " --dry-run --jobs 2");
  ASSERT_EQ(code, 0) << output;
  // Per learner cell: 4 x 40 / 100 + 3 x 40 / 1000 = 1.72 s; per greedy cell 0.12 s; 2 seeds each.
  EXPECT_NE(output.find("dhea_mecd: 2 cells, " + std::string("0.000956") + " core-hours"), std::string::npos)
      << output;
  EXPECT_NE(output.find("greedy: 2 cells, 6.67e-05 core-hours"), std::string::npos) << output;
  EXPECT_NE(output.find("total: 0.00102 core-hours"), std::string::npos) << output;
}

namespace {
/// A finished run's steps (episodes.csv's third column) and its seconds (steps over the summary's rate).
std::pair<double, double> stepsAndSeconds(const fs::path& run) {
  std::istringstream rows(readFile((run / "episodes.csv").string()));
  std::string line;
  std::getline(rows, line);
  double steps = 0;
  while (std::getline(rows, line)) {
    std::istringstream fields(line);
    std::string field;
    for (int i = 0; i < 3; ++i) std::getline(fields, field, ',');
    steps += std::stod(field);
  }
  const auto summary = nlohmann::json::parse(readFile((run / "summary.json").string()));
  return {steps, steps / summary["env_steps_per_second"].get<double>()};
}
}  // namespace

TEST(Experiment, RatesFromCellsAreTheFinishedCellsStepsOverTheirSecondsAndScaleTheProbesOfOtherSizes) {
  const auto dir = tempDir("exp-cells-rates");
  const std::string file =
      gridFile(dir, "[1, 2]", false, std::string("  - ") + kTinyLearner + "\n  - {name: greedy}\n");
  const fs::path out = dir / "run";
  auto [code, output] = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  ASSERT_EQ(code, 0) << output;
  // Probes by hand: the learner at 18 features (the grid's size) and at 9, which the grid lacks.
  const std::string learner = "dhea_mecd{batch_size=16,buffer_size=2000,warmup_steps=40}";
  const nlohmann::json probe18 = {{"train_steps_per_s", 100.0},
                                  {"train_fraction", 0.5},
                                  {"eval_steps_per_s", 1000.0},
                                  {"eval_fraction", 0.5}};
  const nlohmann::json probe9 = {{"train_steps_per_s", 50.0},
                                 {"train_fraction", 0.5},
                                 {"eval_steps_per_s", 400.0},
                                 {"eval_fraction", 0.5}};
  const std::string rates = writeFile(
      dir / "rates.json", nlohmann::json{{"format", "auvlab-rates"},
                                         {"rates", {{learner + "/18", probe18}, {learner + "/9", probe9}}}}
                              .dump());
  std::tie(code, output) =
      runAuvlab("experiment " + file + " --rates-from-cells --out " + out.string() + " --rates " + rates);
  ASSERT_EQ(code, 0) << output;
  const auto r = nlohmann::json::parse(readFile(rates))["rates"];
  const nlohmann::json& cells = r[learner + "/18"];
  EXPECT_EQ(cells["source"], "cells");
  EXPECT_EQ(cells["cells"], 2);
  EXPECT_EQ(cells["probe"], probe18) << "the probe's entry is kept beside the cells'";
  double train_steps = 0, train_s = 0, eval_steps = 0, eval_s = 0;
  for (const char* seed : {"seed-1", "seed-2"}) {
    const fs::path cell = out / "cells" / "s18" / "dhea_mecd" / seed;
    const auto [steps, seconds] = stepsAndSeconds(cell / "train");
    train_steps += steps, train_s += seconds;
    for (const auto& run : fs::directory_iterator(cell)) {  // eval/ and the stages' eval-N/
      if (run.path().filename().string().rfind("eval", 0) != 0) continue;
      const auto [e_steps, e_seconds] = stepsAndSeconds(run.path());
      eval_steps += e_steps, eval_s += e_seconds;
    }
  }
  EXPECT_NEAR(cells["train_steps_per_s"].get<double>(), train_steps / train_s, 1e-6 * train_steps / train_s);
  EXPECT_NEAR(cells["train_fraction"].get<double>(), train_steps / (2 * 4 * 40), 1e-9);
  EXPECT_NEAR(cells["eval_steps_per_s"].get<double>(), eval_steps / eval_s, 1e-6 * eval_steps / eval_s);
  // The size without cells: its probe scaled by what the cells measured against the probe at 18.
  const nlohmann::json& scaled = r[learner + "/9"];
  EXPECT_EQ(scaled["source"], "cells-calibrated");
  EXPECT_EQ(scaled["calibrated_from"], learner + "/18");
  EXPECT_NEAR(scaled["train_steps_per_s"].get<double>(),
              50.0 * cells["train_steps_per_s"].get<double>() / 100.0, 1e-9);
  EXPECT_NEAR(scaled["eval_steps_per_s"].get<double>(),
              400.0 * cells["eval_steps_per_s"].get<double>() / 1000.0, 1e-9);
  EXPECT_EQ(scaled["train_fraction"], cells["train_fraction"]);
  EXPECT_EQ(r["greedy/18"]["source"], "cells");
  EXPECT_FALSE(r["greedy/18"].contains("train_steps_per_s")) << "an untrained agent has no training rate";
  std::tie(code, output) = runAuvlab("experiment " + file + " --dry-run --rates " + rates);
  ASSERT_EQ(code, 0) << output;
  EXPECT_NE(output.find("dhea_mecd: 2 cells, "), std::string::npos) << output;
  EXPECT_NE(output.find("(rates of finished cells)"), std::string::npos) << output;
  // Another grid's directory is refused, naming what differs.
  fs::create_directories(dir / "other");
  const std::string other = gridFile(dir / "other", "[3]", false, "  - {name: greedy}\n");
  std::tie(code, output) =
      runAuvlab("experiment " + other + " --rates-from-cells --out " + out.string() + " --rates " + rates);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find(out.string()), std::string::npos) << output;
}

// A grid records its scenes' files and overrides, not their contents: an edit of a scene file under
// finished cells would mix two worlds in one grid, so every start compares each scene with what its cells
// ran, and --check --out DIR checks DIR as a start would.
TEST(Experiment, ASceneFileEditedUnderFinishedCellsIsRefusedNamingTheKeyThatChanged) {
  const fs::path dir = tempDir("experiment-scene-edited");
  const fs::path scene = dir / "world.yaml";
  writeStepLimitedScene(scene, 20);
  const std::string file = writeFile(
      dir / "grid.yaml", "name: g\nseeds: [1, 2]\neval_episodes: 1\nscenes:\n  - {file: " + scene.string() +
                             ", label: s}\nagents:\n  - {name: greedy}\n");
  const fs::path out = dir / "out";
  auto [rc, said] =
      runAuvlab("experiment " + file + " --out " + out.string() + " --cell s/greedy/seed-1 --quiet");
  ASSERT_EQ(rc, 0) << said;
  writeStepLimitedScene(scene, 22);
  for (const char* how : {" --quiet", " --cell s/greedy/seed-2 --quiet", " --check"}) {
    std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + std::string(how));
    EXPECT_EQ(rc, 2) << how << said;
    EXPECT_NE(said.find("grid.yaml:5:"), std::string::npos) << how << said;
    EXPECT_NE(
        said.find("scene 's' is not the one cell s/greedy/seed-1 ran (scene.episode.max_steps 20 -> 22"),
        std::string::npos)
        << how << said;
    EXPECT_FALSE(fs::exists(out / "cells" / "s" / "greedy" / "seed-2" / "eval")) << how;
  }
  // What is not the world (the scene's description) may change.
  writeFile(scene,
            readFile(writeStepLimitedScene(scene, 20)) + "description: the same world, in other words\n");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  EXPECT_EQ(rc, 0) << said;
  // --check --out checks the folder as a start does: a file, a folder of other files.
  writeFile(dir / "afile", "mine\n");
  fs::create_directories(dir / "other");
  writeFile(dir / "other" / "notes.txt", "mine\n");
  for (const auto& [where, message] : {std::pair<std::string, std::string>{"afile", "is not a folder"},
                                       {"other", "holds other files and no experiment"}}) {
    std::tie(rc, said) = runAuvlab("experiment " + file + " --check --out " + (dir / where).string());
    EXPECT_EQ(rc, 2) << said;
    EXPECT_NE(said.find(message), std::string::npos) << said;
  }
  EXPECT_EQ(readFile((dir / "afile").string()), "mine\n");
  fs::remove_all(dir);
}

// Nothing is written outside a grid's directory, and nothing of a user's is written over: a folder of
// other files is refused as --out, a link planted at DIR/cells is not written through, and an output
// file that is a pipe (or a device) is not replaced.
TEST(Experiment, AFolderOfOtherFilesALinkPlantedInTheGridAndAPipeAsOutputAreRefused) {
  const fs::path dir = tempDir("experiment-hostile-dirs");
  const std::string file = writeFile(
      dir / "grid.yaml", "name: g\ndescription: d\nseeds: [1]\neval_episodes: 1\nscenes:\n  - {file: " +
                             sourcePath("scenes/learning_basic.yaml") +
                             ", label: s, set: {episode.max_steps: 20}}\nagents:\n  - {name: greedy}\n");
  fs::create_directories(dir / "mine");
  writeFile(dir / "mine" / "experiment.yaml", "my own notes\n");
  auto [rc, said] = runAuvlab("experiment " + file + " --out " + (dir / "mine").string() + " --quiet");
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find("holds other files and no experiment"), std::string::npos) << said;
  EXPECT_EQ(readFile((dir / "mine" / "experiment.yaml").string()), "my own notes\n");

  const fs::path out = dir / "out";
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  ASSERT_EQ(rc, 0) << said;
  fs::remove_all(out / "cells");
  fs::create_directories(dir / "victim");
  fs::create_directory_symlink("../victim", out / "cells");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find("through a symbolic link (or cannot be resolved); refusing to write there"),
            std::string::npos)
      << said;
  EXPECT_TRUE(fs::is_empty(dir / "victim"));
  std::tie(rc, said) =
      runAuvlab("experiment " + file + " --cell s/greedy/seed-1 --out " + out.string() + " --quiet");
  EXPECT_EQ(rc, 2) << said;
  EXPECT_TRUE(fs::is_empty(dir / "victim")) << "a cell's own process checks as well";

  fs::remove(out / "cells");
  fs::create_symlink("cells", out / "cells");  // a loop: cannot be resolved, so not known to be inside
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  EXPECT_EQ(rc, 2) << said;
  fs::remove(out / "cells");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  ASSERT_EQ(rc, 0) << said;
  // A link planted at a cell's log.txt is not appended through.
  const fs::path cell = out / "cells" / "s" / "greedy" / "seed-1";
  fs::remove(cell / "cell.json");
  fs::remove(cell / "log.txt");
  writeFile(dir / "bashrc", "mine\n");
  fs::create_symlink(dir / "bashrc", cell / "log.txt");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  EXPECT_EQ(readFile((dir / "bashrc").string()), "mine\n") << said;
  fs::remove(cell / "log.txt");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --out " + out.string() + " --quiet");
  ASSERT_EQ(rc, 0) << said;
  const fs::path pipe = dir / "rates.fifo";
  ASSERT_EQ(::mkfifo(pipe.c_str(), 0644), 0);
  std::tie(rc, said) = runAuvlab("experiment " + file + " --rates-from-cells --out " + out.string() +
                                 " --rates " + pipe.string());
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find("is not a regular file"), std::string::npos) << said;
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(pipe)));
  // Nor a link to one (as /dev/stdout is a link): the link is kept, not replaced by a file.
  fs::create_symlink(pipe, dir / "rates-link.json");
  std::tie(rc, said) = runAuvlab("experiment " + file + " --rates-from-cells --out " + out.string() +
                                 " --rates " + (dir / "rates-link.json").string());
  EXPECT_EQ(rc, 2) << said;
  EXPECT_NE(said.find("or a link to one"), std::string::npos) << said;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "rates-link.json")));
  fs::remove_all(dir);
}
