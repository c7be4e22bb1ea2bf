#include "auvlab/run/experiment.h"

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "auvlab/common/file_io.h"
#include "auvlab/config/schema.h"
#include "auvlab/learning/learner.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"

extern char** environ;

namespace auvlab {
namespace fs = std::filesystem;

template <class V>
void describe(V& v, ExperimentScene& c) {
  v.field("file", c.file, {.doc = "scene file", .required = true, .path = true});
  v.field("label", c.label, {.doc = "name of the scene in cell paths and the report (default: scene name)"});
  v.field("set", c.set, {.doc = "scene overrides, KEY.PATH: VALUE, as with --set"});
}

template <class V>
void describe(V& v, ExperimentAgent& c) {
  v.field("name", c.name, {.doc = "agent alias (built-in, planner or plugin)", .required = true});
  v.field("label", c.label, {.doc = "name in cell paths and the report (default: name)"});
  v.field("params", c.params, {.doc = "the agent's parameters"});
  v.field("train_episodes", c.train_episodes, {.min = -1, .max = 1e8, .doc = "-1: the experiment's"});
  v.field("supervisor", c.supervisor, {.doc = "evaluate with the supervisor on with this planner"});
}

template <class V>
void describe(V& v, ExperimentConfig& c) {
  v.field("name", c.name, {.doc = "experiment name"});
  v.field("description", c.description, {.doc = "free text"});
  v.field("seeds", c.seeds, {.min = 0, .max = 2e9, .doc = "one cell per seed", .required = true});
  v.field("train_episodes", c.train_episodes, {.min = 1, .max = 1e8, .doc = "training episodes per cell"});
  v.field("eval_episodes", c.eval_episodes, {.min = 1, .max = 1e8, .doc = "evaluation episodes per cell"});
  v.field("checkpoint_every", c.checkpoint_every, {.min = 1, .max = 1e8, .doc = "episodes"});
  v.list("scenes", c.scenes, {.required = true});
  v.list("agents", c.agents, {.required = true});
  for (double s : c.seeds) v.check(s == std::floor(s), "seeds", "seeds must be whole numbers");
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
}  // namespace

ExperimentConfig loadExperiment(const std::string& file, const PluginRegistry& registry) {
  if (!fs::exists(file)) throw ConfigError(SourceLocation{file, 0, 0}, "experiment file not found");
  ExperimentConfig c = readConfig<ExperimentConfig>(ConfigNode::loadFile(file));
  c.source_file = file;
  if (c.scenes.empty()) throw ConfigError(SourceLocation{file, 0, 0}, "scenes: the list is empty");
  if (c.agents.empty()) throw ConfigError(SourceLocation{file, 0, 0}, "agents: the list is empty");
  std::set<std::string> labels;
  for (auto& s : c.scenes) {
    const SceneConfig scene = loadScene(s.file, sceneOverrides(s));
    if (s.label.empty()) s.label = scene.name;
    if (!labels.insert("scene/" + s.label).second)
      throw ConfigError(SourceLocation{file, 0, 0}, "scenes: label '" + s.label + "' is used twice");
    registry.require(scene.collision.backend, PluginKind::CollisionBackend);
  }
  for (auto& a : c.agents) {
    if (a.label.empty()) a.label = a.name;
    if (!labels.insert("agent/" + a.label).second)
      throw ConfigError(SourceLocation{file, 0, 0},
                        "agents: label '" + a.label + "' is used twice (give each entry a label)");
    ParamSet(registry.agentParams(a.name), a.params, "agent '" + a.label + "'");
    if (!a.supervisor.empty()) registry.require(a.supervisor, PluginKind::Planner);
  }
  return c;
}

std::vector<ExperimentCell> experimentCells(const ExperimentConfig& c, const PluginRegistry& registry,
                                            const std::string& out_dir) {
  std::vector<ExperimentCell> cells;
  for (const auto& s : c.scenes) {
    // Whether an agent is a learner, asked of the agent itself on this scene (one build per scene).
    const SceneConfig scene = loadScene(s.file, sceneOverrides(s));
    auto assets = SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
    for (const auto& a : c.agents) {
      AgentConfig ac{a.name, a.params};
      const bool learner = dynamic_cast<Learner*>(registry.makeAgent(ac, assets).get()) != nullptr;
      const bool seeded = declares(registry.agentParams(a.name), "seed") && !gives(a.params, "seed");
      for (double sd : c.seeds) {
        ExperimentCell cell;
        cell.scene = &s;
        cell.agent = &a;
        cell.seed = static_cast<std::uint64_t>(sd);
        cell.learner = learner;
        cell.train_episodes = a.train_episodes > 0 ? a.train_episodes : c.train_episodes;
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
  return cells;
}

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void onStopSignal(int) {
  g_stop = 1;
}

/// A child process of this binary with stdout and stderr appended to `log`.
pid_t spawnSelf(const std::vector<std::string>& args, const std::string& log) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("experiment: cannot start " + exe + ": " + std::strerror(rc));
  return pid;
}

int countLines(const fs::path& file) {
  std::ifstream in(file);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

/// The newest checkpoint of a training run ("" when none).
std::string latestCheckpoint(const fs::path& train_dir) {
  const std::string name = readTextFile((train_dir / "checkpoints" / "latest").string());
  return name.empty() ? "" : (train_dir / "checkpoints" / name).string();
}

struct RunningCell {
  const ExperimentCell* cell = nullptr;
  std::string stage;  // "train" or "eval"
  pid_t pid = 0;
  std::chrono::steady_clock::time_point started;
};
}  // namespace

int runExperiment(const ExperimentOptions& o, const PluginRegistry& registry) {
  const ExperimentConfig config = loadExperiment(o.file, registry);
  const std::vector<ExperimentCell> cells = experimentCells(config, registry, o.out_dir);
  fs::create_directories(o.out_dir);
  // The experiment as resolved, and the grid for the report.
  nlohmann::json grid = {{"name", config.name},
                         {"description", config.description},
                         {"file", fs::absolute(o.file).string()},
                         {"git_revision", gitRevision()},
                         {"seeds", config.seeds},
                         {"eval_episodes", config.eval_episodes},
                         {"cells", nlohmann::json::array()}};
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
                             {"dir", fs::relative(c.dir, o.out_dir).string()}});
  }
  writeFileAtomic((fs::path(o.out_dir) / "experiment.json").string(), grid.dump(2) + "\n");
  fs::copy_file(o.file, fs::path(o.out_dir) / "experiment.yaml", fs::copy_options::overwrite_existing);

  const int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<const ExperimentCell*> todo;
  int done = 0;
  for (const auto& c : cells) {
    if (fs::exists(fs::path(c.dir) / "cell.json"))
      ++done;
    else
      todo.push_back(&c);
  }
  spdlog::info("experiment {}: {} cells, {} done, {} to run on {} jobs", config.name, cells.size(), done,
               todo.size(), jobs);

  std::vector<std::string> plugin_args;
  for (const auto& lib : o.plugin_libraries) plugin_args.insert(plugin_args.end(), {"--plugin", lib});
  auto startStage = [&](const ExperimentCell& c, const std::string& stage) {
    fs::create_directories(c.dir);
    std::vector<std::string> args = plugin_args;
    const fs::path dir(c.dir);
    if (stage == "train") {
      args.insert(args.end(), {"train", c.scene->file, "--episodes", std::to_string(c.train_episodes),
                               "--seed", std::to_string(c.seed), "--out", (dir / "train").string(),
                               "--checkpoint-every", std::to_string(config.checkpoint_every), "--quiet"});
      if (fs::exists(dir / "train" / "episodes.csv")) args.push_back("--resume");
    } else {
      args.insert(args.end(),
                  {"run", c.scene->file, "--episodes", std::to_string(config.eval_episodes), "--seed",
                   std::to_string(c.seed + kEvalSeedOffset), "--out", (dir / "eval").string(), "--quiet"});
      if (c.learner) args.insert(args.end(), {"--checkpoint", latestCheckpoint(dir / "train")});
      if (!c.agent->supervisor.empty()) args.insert(args.end(), {"--supervisor", c.agent->supervisor});
      if (fs::exists(dir / "eval" / "episodes.csv")) args.push_back("--resume");
    }
    for (const auto& ov : c.overrides) args.insert(args.end(), {"--set", ov});
    return RunningCell{&c, stage, spawnSelf(args, (dir / "log.txt").string()),
                       std::chrono::steady_clock::now()};
  };

  g_stop = 0;
  auto old_int = std::signal(SIGINT, onStopSignal);
  auto old_term = std::signal(SIGTERM, onStopSignal);
  std::vector<RunningCell> running;
  std::size_t next = 0;
  int failed = 0;
  const auto start = std::chrono::steady_clock::now();
  auto last_report = start - std::chrono::seconds(10);
  const std::size_t total_todo = todo.size();
  while ((next < todo.size() || !running.empty()) && !g_stop) {
    while (running.size() < static_cast<std::size_t>(jobs) && next < todo.size()) {
      const ExperimentCell& c = *todo[next++];
      running.push_back(startStage(c, c.learner ? "train" : "eval"));
    }
    for (std::size_t i = 0; i < running.size();) {
      int status = 0;
      const pid_t r = waitpid(running[i].pid, &status, WNOHANG);
      if (r == 0) {
        ++i;
        continue;
      }
      RunningCell rc = running[i];
      running.erase(running.begin() + static_cast<long>(i));
      const bool ok = r > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (g_stop) break;
      if (!ok) {
        ++failed;
        spdlog::error("cell {} failed in {} (see {}/log.txt)", rc.cell->id(), rc.stage, rc.cell->dir);
        continue;
      }
      if (rc.stage == "train") {
        running.push_back(startStage(*rc.cell, "eval"));
        continue;
      }
      const fs::path dir(rc.cell->dir);
      nlohmann::json cell = {
          {"id", rc.cell->id()},   {"scene", rc.cell->scene->label}, {"agent", rc.cell->agent->label},
          {"seed", rc.cell->seed}, {"learner", rc.cell->learner},    {"status", "done"}};
      if (rc.cell->learner)
        cell["train_summary"] =
            nlohmann::json::parse(readTextFile((dir / "train" / "summary.json").string()));
      cell["eval_summary"] = nlohmann::json::parse(readTextFile((dir / "eval" / "summary.json").string()));
      writeFileAtomic((dir / "cell.json").string(), cell.dump(2) + "\n");
      ++done;
    }
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last_report > std::chrono::seconds(5)) {
      last_report = now;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const std::size_t finished = next - running.size();
      std::string what;
      for (const auto& rc : running) {
        const fs::path csv = fs::path(rc.cell->dir) / rc.stage / "episodes.csv";
        const int rows = std::max(0, countLines(csv) - 1);
        const int of = rc.stage == "train" ? rc.cell->train_episodes : config.eval_episodes;
        what += "  " + rc.cell->id() + " " + rc.stage + " " + std::to_string(rows) + "/" + std::to_string(of);
      }
      const double eta =
          finished > 0 ? elapsed / static_cast<double>(finished) * static_cast<double>(total_todo - finished)
                       : 0;
      spdlog::info("cells done {}/{}, running {}, failed {}, ETA {}{}", done, cells.size(), running.size(),
                   failed, finished > 0 ? std::to_string(static_cast<long>(eta)) + " s" : "-", what);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (g_stop) {
    // Interrupted: stop the children; their checkpoints let the next invocation resume.
    for (const auto& rc : running) kill(rc.pid, SIGTERM);
    for (const auto& rc : running) waitpid(rc.pid, nullptr, 0);
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    throw std::runtime_error("experiment interrupted; run the same command again to resume");
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  spdlog::info("experiment {}: {}/{} cells done, {} failed, {:.0f} s", config.name, done, cells.size(),
               failed, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return failed;
}

}  // namespace auvlab
