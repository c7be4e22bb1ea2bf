#include "auvlab/app/experiment.h"

#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "auvlab/app/seed_roles.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/process.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/config/schema.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/run_lock.h"
#include "auvlab/run/trainer.h"
#include "auvlab/scene/scene_loader.h"
#include "child_commands.h"
#include "entry_errors.h"
#include "json_record.h"
#include "scene_difference.h"

namespace auvlab {
namespace fs = std::filesystem;

template <class V>
void describe(V& v, ExperimentScene& c) {
  v.field("file", c.file, {.doc = "scene file", .required = true, .path = true, .at = &c.at});
  v.field("label", c.label,
          {.doc = "name of the scene in cell paths and the report (default: scene name)", .at = &c.label_at});
  v.check(c.label.empty() || isLabel(c.label), "label", "label '" + c.label + "' is not " + kLabelRule);
  v.field("set", c.set, {.doc = "scene overrides, KEY.PATH: VALUE, as with --set"});
}

template <class V>
void describe(V& v, ExperimentAgent& c) {
  v.field("name", c.name,
          {.doc = "agent alias (built-in, planner or plugin)", .required = true, .at = &c.at});
  v.field("label", c.label, {.doc = "name in cell paths and the report (default: name)", .at = &c.label_at});
  v.check(c.label.empty() || isLabel(c.label), "label", "label '" + c.label + "' is not " + kLabelRule);
  v.field("params", c.params, {.doc = "the agent's parameters"});
  v.field("train_episodes", c.train_episodes, {.min = -1, .max = 1e8, .doc = "-1: the experiment's"});
  v.check(c.train_episodes == -1 || c.train_episodes >= 1, "train_episodes",
          "must be at least 1 (or -1: the experiment's)");
  v.field("supervisor", c.supervisor, {.doc = "evaluate with the supervisor on with this planner"});
}

/// Seeds by role (seed_roles.h): training seeds and evaluation episodes are never those tuning and
/// probing use, and never each other's.
template <class V>
void checkSeedRoles(V& v, ExperimentConfig& c) {
  const char* key = c.train_seeds.empty() ? "seeds" : "train_seeds";
  v.check(c.train_seeds.empty() != c.seeds.empty(), key,
          "give the training seeds once: train_seeds (with eval_seed) or the legacy seeds");
  const std::vector<double>& train = c.train_seeds.empty() ? c.seeds : c.train_seeds;
  constexpr double kExact = 9007199254740992.0;  // 2^53: YAML numbers are read as doubles
  std::set<double> seen;
  for (double s : train) {
    v.check(s == std::floor(s), key, "seeds must be whole numbers");
    v.check(s < kExact, key, "seeds from 2^53 on are not read exactly; give a smaller one");
    v.check(seen.insert(s).second, key,
            "seed " + std::to_string(static_cast<std::uint64_t>(s)) + " is given twice (one cell each)");
    v.check(!isTuningSeed(static_cast<std::uint64_t>(s)), key,
            "training seed " + std::to_string(static_cast<std::uint64_t>(s)) + " is in the tuning range " +
                tuningSeedRange() +
                " (the seeds tuning and probes use): a reported grid never trains on them");
    const double eval = c.eval_seed >= 0 ? c.eval_seed : s + static_cast<double>(kEvalSeedOffset);
    v.check(!isTuningSeed(static_cast<std::uint64_t>(eval)), c.eval_seed >= 0 ? "eval_seed" : key,
            "evaluation seed " + std::to_string(static_cast<std::uint64_t>(eval)) +
                " overlaps the tuning range " + tuningSeedRange() +
                ": its episodes are the ones tuning scored");
    v.check(eval != s, "eval_seed",
            "the evaluation seed equals training seed " + std::to_string(static_cast<std::uint64_t>(s)) +
                ": evaluation episodes would repeat training episodes");
  }
  v.check(c.eval_seed < 0 || c.eval_seed == std::floor(c.eval_seed), "eval_seed", "must be a whole number");
  v.check(c.eval_seed < kExact, "eval_seed", "from 2^53 on it is not read exactly; give a smaller one");
  v.check(c.eval_seed < 0 || !c.train_seeds.empty(), "eval_seed",
          "goes with train_seeds (not the legacy seeds)");
  int largest = c.train_episodes;  // a stage below an agent's own larger budget is that agent's
  for (const ExperimentAgent& a : c.agents) largest = std::max(largest, a.train_episodes);
  for (std::size_t i = 0; i < c.eval_at.size(); ++i) {
    v.check(c.eval_at[i] == std::floor(c.eval_at[i]), "eval_at", "budgets must be whole numbers of episodes");
    v.check(i == 0 || c.eval_at[i] > c.eval_at[i - 1], "eval_at", "budgets must be ascending");
    v.check(c.eval_at[i] < largest, "eval_at",
            "budget " + std::to_string(static_cast<long long>(c.eval_at[i])) +
                " is not below any training budget (train_episodes " + std::to_string(c.train_episodes) +
                ", or an agent's own): no cell would evaluate it");
  }
}

template <class V>
void describe(V& v, ExperimentConfig& c) {
  v.field("name", c.name, {.doc = "experiment name"});
  v.field("description", c.description, {.doc = "free text"});
  v.field("train_seeds", c.train_seeds,
          {.min = 0, .max = 1.8e19, .doc = "training seeds, one cell each (none in the tuning range)"});
  v.field("seeds", c.seeds,
          {.min = 0, .max = 2e9, .doc = "legacy: training seeds, each evaluated on seed + 100000"});
  v.field("eval_seed", c.eval_seed,
          {.min = -1, .max = 1.8e19, .doc = "the evaluation episodes of every cell (-1: the legacy rule)"});
  v.field("eval_at", c.eval_at, {.min = 1, .max = 1e8, .doc = "training budgets also evaluated (eval-N/)"});
  v.field("train_episodes", c.train_episodes, {.min = 1, .max = 1e8, .doc = "training episodes per cell"});
  v.field("eval_episodes", c.eval_episodes, {.min = 1, .max = 1e8, .doc = "evaluation episodes per cell"});
  v.field("checkpoint_every", c.checkpoint_every, {.min = 1, .max = 1e8, .doc = "episodes"});
  v.list("scenes", c.scenes, {.required = true, .at = &c.scenes_at});
  v.list("agents", c.agents, {.required = true, .at = &c.agents_at});
  checkSeedRoles(v, c);
}

std::string ExperimentCell::id() const {
  return scene->label + "/" + agent->label + "/seed-" + std::to_string(seed);
}

namespace {
std::vector<std::string> sceneOverrides(const ExperimentScene& s) {
  std::vector<std::string> out;
  for (const auto& p : s.set) out.push_back(p.key + "=" + p.value);
  return out;
}

bool declares(const std::vector<ParamDecl>& decls, const std::string& name) {
  for (const auto& d : decls)
    if (d.name == name) return true;
  return false;
}

bool gives(const std::vector<ParamValue>& params, const std::string& name) {
  for (const auto& p : params)
    if (p.key == name) return true;
  return false;
}

/// Labels name folders, cell ids and entries of a Slurm script. A label the file gives is checked where
/// it is read; a default one (the scene's name, the agent's alias) here, at the entry.
void checkLabel(const SourceLocation& at, const std::string& what, const std::string& label) {
  if (!isLabel(label))
    throw ConfigError(at,
                      what + ": label '" + label + "' is not " + kLabelRule + " (give the entry a label)");
}
}  // namespace

namespace {
/// Gives each learner cell whose training command equals an earlier cell's (the supervisor is an
/// evaluation setting: the training runs the same scene, agent, parameters, seed and budget) that
/// cell's id in `trains_with`, so the grid trains it once.
void shareEqualTrainings(std::vector<ExperimentCell>& cells) {
  std::map<std::string, const ExperimentCell*> owner;  // training key -> the first cell with it
  for (auto& c : cells) {
    if (!c.learner) continue;
    std::string key =
        c.scene->label + "\n" + std::to_string(c.seed) + "\n" + std::to_string(c.train_episodes);
    for (const auto& ov : c.overrides) key += "\n" + ov;
    const auto [it, first] = owner.emplace(key, &c);
    if (first) continue;
    c.trains_with = it->second->id();
    c.trains_with_dir = it->second->dir;
  }
}
}  // namespace

namespace {
/// The parameters a cell of `a` on scene `s` is given: the scene entry's `set: {agent.params.K: V}` first,
/// then the agent's own (the cell's --set order: the later wins), each at its place in the file.
std::vector<ParamValue> cellParams(const ExperimentScene& s, const ExperimentAgent& a) {
  static const std::string kPrefix = "agent.params.";
  std::vector<ParamValue> out;
  for (const ParamValue& p : s.set)
    if (p.key.rfind(kPrefix, 0) == 0) out.push_back({p.key.substr(kPrefix.size()), p.value, p.where});
  for (const ParamValue& p : a.params) {
    out.erase(std::remove_if(out.begin(), out.end(), [&](const ParamValue& q) { return q.key == p.key; }),
              out.end());
    out.push_back(p);
  }
  return out;
}

/// An agent entry's alias, parameters (with each scene's agent.params overrides) and supervisor against
/// the registry, each error at its entry: a parameter's at its value, an unknown alias or planner at the
/// entry's name; a learner seed in the tuning range, as the set reads it (9e5 is 900000), at its value.
void checkAgent(const ExperimentAgent& a, const std::vector<ExperimentScene>& scenes,
                const PluginRegistry& registry) {
  const std::string what = "agent '" + a.label + "'";
  for (const ExperimentScene& s : scenes) {
    const std::vector<ParamValue> params = cellParams(s, a);
    try {
      // Constructing the set checks every value against the declared parameters.
      const ParamSet checked(registry.agentParams(a.name), params, what);
      if (!a.supervisor.empty()) registry.require(a.supervisor, PluginKind::Planner);
      const auto seed =
          std::find_if(params.begin(), params.end(), [](const auto& p) { return p.key == "seed"; });
      if (seed != params.end() && isTuningSeed(static_cast<std::uint64_t>(checked.integer("seed"))))
        throw ConfigError(seed->where, what + ": params.seed " + seed->value + " is in the tuning range " +
                                           tuningSeedRange() + " (the seeds tuning and probes use)");
    } catch (const ConfigError& e) {
      if (e.where().line > 0) throw;  // a parameter's value, at its own place in the file already
      rethrowAtEntry(e, {}, what, a.at, a.at);
    }
  }
}
}  // namespace

ExperimentConfig loadExperiment(const std::string& file, const PluginRegistry& registry) {
  ExperimentConfig c = readConfig<ExperimentConfig>(ConfigNode::loadFile(file, {}, "experiment file"));
  c.source_file = file;
  if (!c.train_seeds.empty()) c.seeds = c.train_seeds;
  if (c.scenes.empty()) throw ConfigError(c.scenes_at, "scenes: the list is empty");
  if (c.agents.empty()) throw ConfigError(c.agents_at, "agents: the list is empty");
  std::set<std::string> labels;
  for (auto& s : c.scenes) {
    SceneConfig scene;
    try {
      scene = loadScene(s.file, sceneOverrides(s));
      registry.require(scene.collision.backend, PluginKind::CollisionBackend);
    } catch (const ConfigError& e) {
      rethrowAtEntry(e, {{"", &s.set}}, "scene " + s.file, s.at, s.at);
    }
    const SourceLocation& at = s.label_at.line > 0 ? s.label_at : s.at;
    if (s.label.empty()) s.label = scene.name;
    checkLabel(at, "scenes", s.label);
    if (!labels.insert("scene/" + s.label).second)
      throw ConfigError(at, "scenes: label '" + s.label + "' is used twice");
  }
  for (auto& a : c.agents) {
    const SourceLocation& at = a.label_at.line > 0 ? a.label_at : a.at;
    if (a.label.empty()) a.label = a.name;
    checkLabel(at, "agents", a.label);
    if (!labels.insert("agent/" + a.label).second)
      throw ConfigError(at, "agents: label '" + a.label + "' is used twice (give each entry a label)");
    checkAgent(a, c.scenes, registry);
  }
  return c;
}

std::vector<ExperimentCell> experimentCells(const ExperimentConfig& c, const PluginRegistry& registry,
                                            const std::string& out_dir, const std::string& only_scene) {
  std::vector<ExperimentCell> cells;
  for (const auto& s : c.scenes) {
    if (!only_scene.empty() && s.label != only_scene) continue;
    for (const auto& a : c.agents) {
      const bool learner = registry.isLearner(a.name);
      const bool seeded = declares(registry.agentParams(a.name), "seed") && !gives(a.params, "seed");
      for (double sd : c.seeds) {
        ExperimentCell cell;
        cell.scene = &s;
        cell.agent = &a;
        cell.seed = static_cast<std::uint64_t>(sd);
        cell.eval_seed =
            c.eval_seed >= 0 ? static_cast<std::uint64_t>(c.eval_seed) : cell.seed + kEvalSeedOffset;
        cell.learner = learner;
        cell.train_episodes = a.train_episodes > 0 ? a.train_episodes : c.train_episodes;
        for (double b : c.eval_at)
          if (learner && b < cell.train_episodes) cell.eval_at.push_back(static_cast<int>(b));
        cell.dir = (fs::path(out_dir) / "cells" / s.label / a.label / ("seed-" + std::to_string(cell.seed)))
                       .string();
        cell.overrides = sceneOverrides(s);
        cell.overrides.push_back("agent.name=" + a.name);
        for (const auto& p : a.params) cell.overrides.push_back("agent.params." + p.key + "=" + p.value);
        if (seeded) cell.overrides.push_back("agent.params.seed=" + std::to_string(cell.seed));
        cells.push_back(std::move(cell));
      }
    }
  }
  shareEqualTrainings(cells);
  return cells;
}

namespace {
/// The newest checkpoint of a training run ("" when none).
std::string latestCheckpoint(const fs::path& train_dir) {
  const std::string name = readTextFile((train_dir / "checkpoints" / "latest").string());
  return name.empty() ? "" : (train_dir / "checkpoints" / name).string();
}

/// The checkpoint of stage "eval-N": the training's ckpt-N, pinned by train --checkpoint-at.
std::string stageCheckpoint(const fs::path& train_dir, const std::string& stage) {
  char name[32];
  std::snprintf(name, sizeof name, "ckpt-%06d", std::stoi(stage.substr(5)));
  return (train_dir / "checkpoints" / name).string();
}

std::string joinBudgets(const std::vector<int>& budgets) {
  std::string out;
  for (int b : budgets) out += (out.empty() ? "" : ",") + std::to_string(b);
  return out;
}

/// The command line of one stage of a cell ("train", "eval-N" or "eval"), without the executable.
std::vector<std::string> stageArgs(const ExperimentConfig& config, const ExperimentCell& c,
                                   const std::vector<std::string>& plugin_libraries,
                                   const std::string& stage) {
  const fs::path dir(c.dir);
  if (stage == "train") {
    TrainChild train{plugin_libraries, c.scene->file, c.seed, c.train_episodes, (dir / "train").string()};
    train.checkpoint_every = config.checkpoint_every;
    if (!c.eval_at.empty()) train.checkpoint_at = joinBudgets(c.eval_at);
    train.resume = fs::exists(dir / "train" / "episodes.csv");
    train.overrides = c.overrides;
    return trainArgs(train);
  }
  // "eval" (the final budget: the latest checkpoint) or "eval-N" (the checkpoint after N episodes).
  RunChild run{plugin_libraries, c.scene->file, c.eval_seed, config.eval_episodes, (dir / stage).string()};
  if (c.learner)
    run.checkpoint =
        stage == "eval" ? latestCheckpoint(dir / "train") : stageCheckpoint(dir / "train", stage);
  run.supervisor = c.agent->supervisor;
  if (fs::exists(dir / stage / "episodes.csv")) run.flags.push_back("--resume");
  run.overrides = c.overrides;
  return runArgs(run);
}

/// One stage of a cell as a child process of this binary, its output appended to `log`.
int runStage(const ExperimentConfig& config, const ExperimentCell& cell, const ExperimentOptions& o,
             const std::string& stage, const std::string& log) {
  return runSelfLogged(stageArgs(config, cell, o.plugin_libraries, stage), log);
}

/// A cell sharing another's training gets DIR/train as a relative symlink to the owner's DIR/train
/// (created first, empty), so the report, --status and a copied experiment directory read it as its own.
/// A DIR/train already there (a link, or a training of its own from an older grid) is kept.
void linkSharedTraining(const ExperimentCell& cell) {
  // The target first, also when the link is there: a link copied without its target (a packed or
  // partly copied experiment directory) must not leave the training's directory missing.
  const fs::path link = fs::path(cell.dir) / "train", target = fs::path(cell.trains_with_dir) / "train";
  const fs::path cells = fs::path(cell.dir).parent_path().parent_path().parent_path();  // DIR/cells
  requireWithin(cells, target);
  fs::create_directories(target);
  if (fs::exists(fs::symlink_status(link))) return;
  fs::create_directory_symlink(fs::relative(target, cell.dir), link);
}

/// Whether CELL_DIR/train holds a training of `episodes` (its summary says so): the train stage's skip
/// and the local scheduler's "only the evaluation is left" ask the same.
bool trainingFinished(const fs::path& cell_dir, int episodes) {
  const auto trained = readTrainSummary(cell_dir / "train");
  return trained && trained->episodes >= episodes;
}

/// The train stage: trains DIR/train to the cell's budget unless its summary says it holds it. A
/// shared training is run by whichever of its cells gets there first; the other waits for it (the
/// local scheduler starts such a cell only once no running cell shares its training; Slurm tasks wait).
int trainStage(const ExperimentConfig& config, const ExperimentCell& cell, const ExperimentOptions& o,
               const std::string& log) {
  if (!cell.trains_with.empty()) linkSharedTraining(cell);
  const fs::path train = fs::path(cell.dir) / "train";
  bool said = false;
  for (;;) {
    if (trainingFinished(cell.dir, cell.train_episodes))
      return kExitOk;  // a finished one is not started again
    if (const long pid = RunDirectoryLock::holder(train); pid != 0) {
      if (!said)
        spdlog::info(
            "cell {}: its training directory is in use by pid {} (a cell sharing the training); "
            "waiting for it",
            cell.id(), pid);
      said = true;
      if (stopRequested()) return kExitInterrupted;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      continue;
    }
    const int code = runStage(config, cell, o, "train", log);
    // Refused because the other cell took the directory's lock first: wait for it as above, or, if it
    // has finished the training meanwhile (a short one can, between the refusal and this check), done.
    if (code == kExitBadInput &&
        (RunDirectoryLock::holder(train) != 0 || trainingFinished(cell.dir, cell.train_episodes)))
      continue;
    return code;
  }
}

/// A cell's stages in order: train (learners), eval-N for each stage budget, eval.
std::vector<std::string> cellStages(const ExperimentCell& c) {
  std::vector<std::string> stages;
  if (c.learner) stages.push_back("train");
  for (int b : c.eval_at) stages.push_back("eval-" + std::to_string(b));
  stages.push_back("eval");
  return stages;
}

nlohmann::json cellRecord(const ExperimentCell& c) {
  const fs::path dir(c.dir);
  nlohmann::json cell = {{"id", c.id()},   {"scene", c.scene->label}, {"agent", c.agent->label},
                         {"seed", c.seed}, {"learner", c.learner},    {"status", "done"}};
  if (!c.trains_with.empty()) cell["trains_with"] = c.trains_with;
  if (c.learner) cell["train_summary"] = readJsonRecord(dir / "train" / "summary.json");
  cell["eval_summary"] = readJsonRecord(dir / "eval" / "summary.json");
  cell["eval_seed"] = c.eval_seed;
  for (int b : c.eval_at)
    cell["stage_summaries"][std::to_string(b)] =
        readJsonRecord(dir / ("eval-" + std::to_string(b)) / "summary.json");
  return cell;
}
}  // namespace

std::vector<std::string> cellCommand(const ExperimentOptions& o) {
  std::vector<std::string> argv{selfExecutable()};
  for (const auto& a : pluginArgs(o.plugin_libraries)) argv.push_back(a);
  argv.insert(argv.end(), {"experiment", fs::absolute(o.file).string(), "--out",
                           fs::absolute(o.out_dir).string(), "--quiet", "--cell"});
  return argv;
}

namespace {
namespace {
/// Seeds and budgets as the whole numbers they were checked to be (YAML numbers are read as doubles):
/// experiment.json and the messages comparing it show 11, not 11.0; an older grid's 11.0 equals 11.
std::vector<std::uint64_t> wholeNumbers(const std::vector<double>& values) {
  std::vector<std::uint64_t> out(values.size());
  std::transform(values.begin(), values.end(), out.begin(),
                 [](double v) { return static_cast<std::uint64_t>(v); });
  return out;
}
}  // namespace

/// DIR/experiment.json: the resolved grid, every cell's scene, agent, parameters, --set arguments, seed
/// and directory.
nlohmann::json gridRecord(const ExperimentOptions& o, const ExperimentConfig& config,
                          const std::vector<ExperimentCell>& cells) {
  nlohmann::json grid = {{"name", config.name},
                         {"description", config.description},
                         {"file", fs::absolute(o.file).string()},
                         {"git_revision", gitRevision()},
                         {"seeds", wholeNumbers(config.seeds)},
                         {"eval_episodes", config.eval_episodes},
                         {"checkpoint_every", config.checkpoint_every},
                         {"cells", nlohmann::json::array()}};
  // Written only when the file sets them, so that a grid of the legacy form records what it always did.
  if (config.eval_seed >= 0) grid["eval_seed"] = static_cast<std::uint64_t>(config.eval_seed);
  if (!config.eval_at.empty()) grid["eval_at"] = wholeNumbers(config.eval_at);
  for (const auto& c : cells) {
    nlohmann::json params = nlohmann::json::object();
    for (const auto& p : c.agent->params) params[p.key] = p.value;
    grid["cells"].push_back({{"id", c.id()},
                             {"scene", c.scene->label},
                             {"scene_file", fs::absolute(c.scene->file).string()},
                             {"agent", c.agent->label},
                             {"agent_name", c.agent->name},
                             {"seed", c.seed},
                             {"learner", c.learner},
                             {"train_episodes", c.learner ? c.train_episodes : 0},
                             {"params", params},
                             {"overrides", c.overrides},
                             {"dir", fs::relative(c.dir, o.out_dir).string()}});
    if (!c.trains_with.empty()) grid["cells"].back()["trains_with"] = c.trains_with;
    if (!c.agent->supervisor.empty()) grid["cells"].back()["supervisor"] = c.agent->supervisor;
  }
  return grid;
}

/// What makes two grids one, as "KEY" -> value: everything a cell computes or is named by; not the
/// description or the git revision. A scene file is [its path, its path relative to the experiment
/// file]; either equal is the same scene, so that a file copied elsewhere on one machine, or a directory
/// moved with its checkout (another machine, a packed experiment) still resumes. A grid written before
/// experiment.json recorded checkpoint_every (2026-12-24) is compared on what it records.
std::map<std::string, nlohmann::json> gridIdentity(const nlohmann::json& grid, bool full) {
  std::map<std::string, nlohmann::json> out;
  for (const char* key : {"name", "seeds", "eval_episodes", "checkpoint_every"})
    if (grid.contains(key)) out[key] = grid[key];
  // Absent in a grid of the legacy form (and in grids written before seed roles): their defaults, so a
  // file that gains an evaluation seed or stages is another grid.
  out["eval_seed"] = grid.value("eval_seed", nlohmann::json(-1));
  out["eval_at"] = grid.value("eval_at", nlohmann::json::array());
  const fs::path base = fs::path(grid.value("file", "")).parent_path();
  for (const auto& c : grid.value("cells", nlohmann::json::array())) {
    const std::string cell = "cell " + c.value("id", "?");
    out[cell] = nlohmann::json();  // the cell is in the grid
    for (const char* key : {"scene", "agent", "seed", "learner", "train_episodes"})
      if (c.contains(key)) out[cell + " " + key] = c[key];
    if (!full)  // else the overrides hold the agent's name and parameters, with the scene's --set
      for (const char* key : {"agent_name", "params"})
        if (c.contains(key)) out[cell + " " + key] = c[key];
    const fs::path scene = c.value("scene_file", "");
    out[cell + " scene file"] = {scene.string(), scene.lexically_relative(base).string()};
    if (!full) continue;
    out[cell + " overrides"] = c.value("overrides", nlohmann::json::array());
    out[cell + " supervisor"] = c.value("supervisor", "");
    out[cell + " trains_with"] = c.value("trains_with", "");
  }
  return out;
}

bool endsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

/// "KEY: X in the directory, Y in the file", or "" when X and Y are the same. Of two lists of --set
/// arguments only the ones in one of them are shown; a scene file is the same when its path or its
/// path relative to the experiment file is.
std::string difference(const std::string& key, const nlohmann::json& x, const nlohmann::json& y) {
  if (endsWith(key, " scene file") ? x[0] == y[0] || x[1] == y[1] : x == y) return "";
  if (endsWith(key, " scene file"))
    return key + ": " + x[0].dump() + " in the directory, " + y[0].dump() + " in the file";
  if (!endsWith(key, " overrides") || !x.is_array() || !y.is_array())
    return key + ": " + x.dump() + " in the directory, " + y.dump() + " in the file";
  const auto only = [](const nlohmann::json& of, const nlohmann::json& other) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : of)
      if (std::find(other.begin(), other.end(), v) == other.end()) out.push_back(v);
    return out;
  };
  return key + ": " + only(x, y).dump() + " in the directory, " + only(y, x).dump() + " in the file";
}

/// The differences between the grid recorded in a directory and the one a file gives ("" when none),
/// the grid's own keys first, then the cells'.
std::string gridDifferences(const nlohmann::json& there, const nlohmann::json& here) {
  const bool full = there.contains("checkpoint_every") && here.contains("checkpoint_every");
  const auto a = gridIdentity(there, full), b = gridIdentity(here, full);
  std::vector<std::string> diffs;
  for (const auto& [key, value] : a) {
    const auto it = b.find(key);
    if (it == b.end() && value.is_null())
      diffs.push_back(key + " is in the directory's grid only");
    else if (it != b.end())
      if (std::string d = difference(key, value, it->second); !d.empty()) diffs.push_back(d);
  }
  for (const auto& [key, value] : b)
    if (value.is_null() && !a.count(key)) diffs.push_back(key + " is in the file's grid only");
  std::stable_partition(diffs.begin(), diffs.end(),
                        [](const std::string& d) { return d.rfind("cell ", 0) != 0; });
  std::string out;
  for (std::size_t i = 0; i < diffs.size() && i < 3; ++i) out += (i ? "; " : "") + diffs[i];
  if (diffs.size() > 3) out += "; and " + std::to_string(diffs.size() - 3) + " more";
  return out;
}

/// One experiment per directory: refuses a DIR whose experiment.json holds another grid than `grid`
/// (another file, or this one changed since it ran), since running would mix two grids' cells.
void checkGridOwner(const std::string& out_dir, const nlohmann::json& grid) {
  const fs::path record = fs::path(out_dir) / "experiment.json";
  std::string problem;
  const PathKind kind = pathKind(record, &problem);
  if (kind == PathKind::Missing) return;
  if (kind == PathKind::Unusable) throw ConfigError(SourceLocation{record.string(), 0, 0}, problem);
  nlohmann::json there;
  std::string differences;
  try {
    there = nlohmann::json::parse(readTextFile(record.string()));
    if (!there.is_object()) throw std::invalid_argument("not an object");
    differences = gridDifferences(there, grid);
  } catch (const std::exception& e) {  // not JSON, or JSON of another shape
    throw ConfigError(SourceLocation{record.string(), 0, 0},
                      std::string("not a grid (") + e.what() + "), so the directory's experiment is unknown");
  }
  if (!differences.empty())
    throw ConfigError(SourceLocation{out_dir, 0, 0},
                      "holds the grid of another experiment (" + there.value("file", std::string("?")) +
                          "), or of this file before it changed: " + differences +
                          ". A directory holds one experiment's cells: give another --out");
}
}  // namespace

/// --out DIR: a new or empty folder, or an experiment's (its experiment.json, or the cells/ that `--cell`
/// processes write); a folder of other files is refused rather than written over (its experiment.yaml,
/// slurm/ or report/ would be replaced).
void requireExperimentFolder(const fs::path& dir) {
  const PathKind kind = pathKind(dir);
  if (kind == PathKind::Missing) return;
  if (kind != PathKind::Directory)
    throw ConfigError(SourceLocation{dir.string(), 0, 0},
                      "--out: is not a folder; give a new or empty folder");
  if (pathKind(dir / "experiment.json") == PathKind::File ||
      fs::is_directory(fs::symlink_status(dir / "cells")))
    return;
  if (!holdsOnly(dir, {".lock"}))
    throw ConfigError(SourceLocation{dir.string(), 0, 0},
                      "--out: the folder holds other files and no experiment (experiment.json); give a new "
                      "or empty folder");
}

namespace {
/// The grid records each cell's scene file and overrides, not the file's contents: a scene file (or one
/// it includes) edited under finished cells would put cells of two worlds in one grid. Each scene's
/// resolved form is compared with what a cell of it ran (its train/ or eval/ config.yaml), on the keys
/// both hold (a build of another version may write more or fewer, each at its default).
void checkScenesUnchanged(const ExperimentConfig& config, const std::vector<ExperimentCell>& cells) {
  for (const ExperimentScene& s : config.scenes) {
    for (const ExperimentCell& c : cells) {
      if (c.scene != &s) continue;
      const fs::path dir(c.dir);
      const fs::path ran = pathKind(dir / "eval" / "config.yaml") == PathKind::File
                               ? dir / "eval" / "config.yaml"
                               : dir / "train" / "config.yaml";
      if (pathKind(ran) != PathKind::File) continue;
      const std::string d =
          worldDifference(ran, YAML::Load(resolvedSceneYaml(loadScene(s.file, sceneOverrides(s)))));
      if (!d.empty())
        throw ConfigError(s.at, "scene '" + s.label + "' is not the one cell " + c.id() + " ran (" + d +
                                    ", " + ran.string() +
                                    "): its file, or one it includes, changed since; a grid's "
                                    "cells run one world (restore the file, or give a new --out)");
      break;  // one cell of the scene stands for all: each cell of it was checked against the first
    }
  }
}
}  // namespace

void checkExperimentDirectory(const ExperimentOptions& o, const ExperimentConfig& config,
                              const std::vector<ExperimentCell>& cells) {
  requireExperimentFolder(o.out_dir);
  checkGridOwner(o.out_dir, gridRecord(o, config, cells));
  checkScenesUnchanged(config, cells);
}

std::vector<ExperimentCell> prepareExperiment(const ExperimentOptions& o, const PluginRegistry& registry,
                                              ExperimentConfig& config,
                                              std::optional<RunDirectoryLock>& owner) {
  config = loadExperiment(o.file, registry);
  std::vector<ExperimentCell> cells = experimentCells(config, registry, o.out_dir);
  requireExperimentFolder(o.out_dir);
  owner.emplace(o.out_dir);  // one process per grid directory: a second one is refused (exit 2)
  const nlohmann::json grid = gridRecord(o, config, cells);
  checkGridOwner(o.out_dir, grid);
  checkScenesUnchanged(config, cells);
  writeFileAtomic((fs::path(o.out_dir) / "experiment.json").string(), grid.dump(2) + "\n");
  writeFileAtomic((fs::path(o.out_dir) / "experiment.yaml").string(), readTextFile(o.file));
  return cells;
}

int runExperimentCell(const ExperimentOptions& o, const std::string& cell_id,
                      const PluginRegistry& registry) {
  const ExperimentConfig config = loadExperiment(o.file, registry);
  const std::string scene_label = cell_id.substr(0, cell_id.find('/'));
  const std::vector<ExperimentCell> cells = experimentCells(config, registry, o.out_dir, scene_label);
  const auto it = std::find_if(cells.begin(), cells.end(), [&](const auto& c) { return c.id() == cell_id; });
  if (it == cells.end())
    throw ConfigError(SourceLocation{o.file, 0, 0},
                      "--cell " + cell_id + ": no such cell (`auvlab experiment FILE --check` lists them)");
  const ExperimentCell& cell = *it;
  checkScenesUnchanged(config, cells);  // a cell started alone (a Slurm task) runs the grid's world too
  const fs::path dir(cell.dir);
  requireWithin(o.out_dir, dir);
  for (const std::string& stage : cellStages(cell)) requireWithin(o.out_dir, dir / stage);
  const RunDirectoryLock lock(dir);  // one process per cell, whichever backend started it
  if (fs::exists(dir / "cell.json")) return kExitOk;
  fs::remove(dir / "failed.json");
  const std::string log = (dir / "log.txt").string();
  for (const std::string& stage : cellStages(cell)) {
    const int code =
        stage == "train" ? trainStage(config, cell, o, log) : runStage(config, cell, o, stage, log);
    if (stopRequested()) return kExitInterrupted;  // the stage checkpointed; the next start resumes
    if (code != kExitOk) {
      const nlohmann::json failed = {{"id", cell.id()}, {"stage", stage}, {"exit_code", code}, {"log", log}};
      writeFileAtomic((dir / "failed.json").string(), failed.dump(2) + "\n");
      spdlog::error("cell {} failed in {} with exit code {} (see {})", cell.id(), stage, code, log);
      return kExitCellsFailed;
    }
  }
  writeFileAtomic((dir / "cell.json").string(), cellRecord(cell).dump(2) + "\n");
  return kExitOk;
}

CellProgress cellProgress(const std::string& cell_dir, bool learner, int train_episodes, int eval_episodes) {
  const fs::path dir(cell_dir);
  CellProgress p;
  const bool eval = !learner || fs::exists(dir / "eval" / "episodes.csv");
  p.stage = eval ? "eval" : "train";
  p.of = eval ? eval_episodes : train_episodes;
  std::ifstream table(dir / p.stage / "episodes.csv");
  p.started = static_cast<bool>(table);
  for (std::string line; std::getline(table, line);) ++p.rows;
  p.rows = std::max(0, p.rows - 1);  // the header
  return p;
}

namespace {
struct RunningCell {
  const ExperimentCell* cell = nullptr;
  pid_t pid = 0;
};

/// "  <id> train 12/60" for each running cell.
std::string runningCells(const ExperimentConfig& config, const std::vector<RunningCell>& running) {
  std::string what;
  for (const auto& rc : running)
    what +=
        "  " + rc.cell->id() + " " +
        cellProgress(rc.cell->dir, rc.cell->learner, rc.cell->train_episodes, config.eval_episodes).text();
  return what;
}
}  // namespace

namespace {
/// Whether another process holds the cell's directory (a cell of an earlier run still stopping, a Slurm
/// task, a `--cell` run by hand): the cell then waits for it rather than fail on its lock. Says so once.
bool heldElsewhere(const ExperimentCell& c, std::set<std::string>& announced) {
  const long pid = RunDirectoryLock::holder(c.dir);
  if (pid != 0 && announced.insert(c.id()).second)
    spdlog::info("cell {}: its directory is in use by pid {}; it waits for it", c.id(), pid);
  return pid != 0;
}

/// The next cell to start from todo[next...]: a cell whose shared training is finished comes first (it
/// has only its evaluation left, after which nothing needs that training's checkpoints); else the
/// first in order. Never a cell whose training a running cell is running: it waits in the queue, not
/// in a slot, for the cell that trains it; nor one whose directory another process holds.
std::vector<const ExperimentCell*>::iterator nextCell(std::vector<const ExperimentCell*>& todo,
                                                      std::size_t next,
                                                      const std::vector<RunningCell>& running,
                                                      std::set<std::string>& announced) {
  const auto trains_now = [&](const ExperimentCell* c) {
    return std::any_of(running.begin(), running.end(), [&](const RunningCell& rc) {
      return c->learner && rc.cell->learner && rc.cell->trainingOwner() == c->trainingOwner();
    });
  };
  const auto free = [&](const ExperimentCell* c) { return !trains_now(c) && !heldElsewhere(*c, announced); };
  const auto begin = todo.begin() + static_cast<long>(next);
  const auto evaluation_only = std::find_if(begin, todo.end(), [&](const ExperimentCell* c) {
    return !c->trains_with.empty() && free(c) && trainingFinished(c->trains_with_dir, c->train_episodes);
  });
  return evaluation_only != todo.end() ? evaluation_only : std::find_if(begin, todo.end(), free);
}
}  // namespace

int runExperiment(const ExperimentOptions& o, const PluginRegistry& registry) {
  ExperimentConfig config;
  std::optional<RunDirectoryLock> owner;
  const std::vector<ExperimentCell> cells = prepareExperiment(o, registry, config, owner);
  const int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<const ExperimentCell*> todo;
  int done = 0;
  for (const auto& c : cells) {
    if (fs::exists(fs::path(c.dir) / "cell.json"))
      ++done;
    else
      todo.push_back(&c);
  }
  spdlog::info("experiment {}: {} cells, {} done, {} to run, {} at a time", config.name, cells.size(), done,
               todo.size(), jobs);

  installStopSignalHandlers();
  std::vector<RunningCell> running;
  std::set<std::string> announced;  // cells said to wait for another process
  std::size_t next = 0;
  int failed = 0;
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start - std::chrono::seconds(10);
  while ((next < todo.size() || !running.empty()) && !stopRequested()) {
    while (running.size() < static_cast<std::size_t>(jobs) && next < todo.size()) {
      const auto ready = nextCell(todo, next, running, announced);
      if (ready == todo.end()) break;
      std::rotate(todo.begin() + static_cast<long>(next), ready, ready + 1);  // keeps the others' order
      const ExperimentCell& c = *todo[next++];
      requireWithin(o.out_dir, c.dir);  // a link planted at DIR/cells/... must not take the cell elsewhere
      fs::create_directories(c.dir);
      std::vector<std::string> argv = cellCommand(o);
      argv.push_back(c.id());
      running.push_back({&c, spawnLogged(argv, (fs::path(c.dir) / "log.txt").string())});
    }
    for (std::size_t i = 0; i < running.size();) {
      int status = 0;
      const pid_t r = waitpid(running[i].pid, &status, WNOHANG);
      if (r == 0) {
        ++i;
        continue;
      }
      const ExperimentCell& c = *running[i].cell;
      running.erase(running.begin() + static_cast<long>(i));
      if (stopRequested()) break;
      if (r > 0 && WIFEXITED(status) && WEXITSTATUS(status) == kExitOk) {
        ++done;
      } else {
        ++failed;
        spdlog::error("cell {} failed (see {}/log.txt)", c.id(), c.dir);
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last_report > std::chrono::seconds(5)) {
      last_report = now;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const std::size_t finished = next - running.size();
      const double eta =
          finished > 0 ? elapsed / static_cast<double>(finished) * static_cast<double>(todo.size() - finished)
                       : 0;
      spdlog::info("cells done {}/{}, running {}, failed {}, ETA {}{}", done, cells.size(), running.size(),
                   failed, finished > 0 ? std::to_string(static_cast<long>(eta)) + " s" : "-",
                   runningCells(config, running));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (stopRequested()) {
    // Interrupted: pass the signal on; each cell's stage checkpoints, and the next invocation resumes.
    for (const auto& rc : running) kill(rc.pid, stopSignal());
    for (const auto& rc : running) waitpid(rc.pid, nullptr, 0);
    throw Interrupted("experiment stopped by a signal; run the same command again to resume");
  }
  spdlog::info("experiment {}: {}/{} cells done, {} failed, {:.0f} s", config.name, done, cells.size(),
               failed, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return failed;
}

}  // namespace auvlab
