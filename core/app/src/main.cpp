// The `auvlab` command line. CLI11 is included only here (it costs seconds per file that includes it).
// Exit codes: common/error.h (0 ok, 1 internal error, 2 bad input, 3 `plan` found no path, 4 an
// experiment cell failed, 5 stopped by a signal at a resumable point).

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "auvlab/app/episode_view.h"
#include "auvlab/app/experiment.h"
#include "auvlab/app/experiment_cost.h"
#include "auvlab/app/experiment_status.h"
#include "auvlab/app/planner_benchmark.h"
#include "auvlab/app/regress.h"
#include "auvlab/app/report.h"
#include "auvlab/app/seed_roles.h"
#include "auvlab/app/slurm_backend.h"
#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/install_layout.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/plugin_api/planner.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/run/trainer.h"
#include "auvlab/scene/scene_loader.h"
#include "scene_difference.h"

namespace {
namespace fs = std::filesystem;

int validate(const std::vector<std::string>& files, const std::vector<std::string>& overrides,
             const auvlab::PluginRegistry& registry) {
  int bad = 0;
  for (const auto& f : files) {
    try {
      const auvlab::SceneConfig scene = auvlab::loadScene(f, overrides);
      // The agent and backends a scene names must exist, with valid parameters.
      // Constructing the set checks every value against the declared parameters.
      const auvlab::ParamSet checked(registry.agentParams(scene.agent.name), scene.agent.params,
                                     "agent '" + scene.agent.name + "'");
      registry.require(scene.collision.backend, auvlab::PluginKind::CollisionBackend);
      if (scene.supervisor.enabled) {
        registry.require(scene.supervisor.planner, auvlab::PluginKind::Planner);
        auvlab::warnSupervisorPreconditions(scene, overrides);
      }
      // Every mesh loads and is usable (finite, valid indices, a surface, sane bounds).
      const auto assets =
          auvlab::SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
      for (const auto& w : auvlab::sceneWarnings(*assets)) std::cerr << f << ": warning: " << w << "\n";
      std::cout << f << ": ok (" << scene.name << ", " << scene.obstacles.size() << " obstacles, "
                << scene.targets.count << " targets, " << scene.observation.preset << " features)\n";
      std::cout << f << ": seabed query: " << assets->seabedQuery() << "\n";
    } catch (const auvlab::ConfigError& e) {
      std::cerr << e.what() << "\n";
      ++bad;
    }
  }
  return bad ? auvlab::kExitBadInput : 0;
}

int listPlugins(auvlab::PluginRegistry& registry, bool json) {
  registry.loadAll();
  nlohmann::json out;
  out["plugins"] = nlohmann::json::array();
  for (const auvlab::PluginInfo* p : registry.all()) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& d : p->params) {
      params.push_back({{"name", d.name},
                        {"type", d.typeName()},
                        {"default", d.default_value},
                        {"min", d.min},
                        {"max", d.max},
                        {"choices", d.choices},
                        {"doc", d.doc}});
      // Where `auvlab tune` searches it (plugin_api/params.h); absent when it is not searched.
      if (d.search.kind == auvlab::ParamSearch::Kind::Choices)
        params.back()["search"] = {{"choices", d.search.choices}};
      else if (d.search.kind == auvlab::ParamSearch::Kind::Range && d.type == auvlab::ParamDecl::Type::Int)
        params.back()["search"] = {
            {"low", std::lround(d.search.low)}, {"high", std::lround(d.search.high)}, {"log", d.search.log}};
      else if (d.search.kind == auvlab::ParamSearch::Kind::Range)
        params.back()["search"] = {{"low", d.search.low}, {"high", d.search.high}, {"log", d.search.log}};
    }
    out["plugins"].push_back({{"alias", p->alias},
                              {"kind", auvlab::kindName(p->kind)},
                              {"library", p->library},
                              {"version", p->version},
                              {"description", p->description},
                              {"params", params}});
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& p : out["plugins"]) {
    std::cout << p["alias"].get<std::string>() << "  [" << p["kind"].get<std::string>() << "]  v"
              << p["version"].get<std::string>() << "  " << p["library"].get<std::string>() << "\n    "
              << p["description"].get<std::string>() << "\n";
    for (const auto& d : p["params"]) {
      std::cout << "    - " << d["name"].get<std::string>() << " (" << d["type"].get<std::string>()
                << ", default " << d["default"].get<std::string>() << "): " << d["doc"].get<std::string>();
      if (d.contains("search")) {
        const auto& s = d["search"];
        std::cout << " [tune: "
                  << (s.contains("choices") ? s["choices"].dump()
                                            : s["low"].dump() + " .. " + s["high"].dump() +
                                                  (s["log"].get<bool>() ? ", log" : ""))
                  << "]";
      }
      std::cout << "\n";
    }
  }
  std::cout << "search path:";
  for (const auto& d : registry.searchPath()) std::cout << "\n  " << d;
  std::cout << "\n";
  return 0;
}

auvlab::Vec3 parsePoint(const std::string& text, const std::string& flag) {
  std::stringstream ss(text);
  auvlab::Vec3 p;
  char comma = 0;
  if (!(ss >> p.x() >> comma >> p.y() >> comma >> p.z()) || !ss.eof() || !p.allFinite())
    throw auvlab::ConfigError(flag + " must be X,Y,Z in metres, got '" + text + "'");
  return p;
}

/// A point given on the command line, refused when it is outside the scene's workspace (a planner would
/// otherwise report a path to it as solved).
auvlab::Vec3 parseWorkspacePoint(const std::string& text, const std::string& flag,
                                 const auvlab::SceneConfig& scene) {
  auvlab::Vec3 p_W = parsePoint(text, flag);
  const auvlab::WorkspaceConfig& w = scene.workspace;
  if ((p_W.array() < w.min.array()).any() || (p_W.array() > w.max.array()).any()) {
    std::ostringstream box;
    box << "[" << w.min.x() << ", " << w.max.x() << "] x [" << w.min.y() << ", " << w.max.y() << "] x ["
        << w.min.z() << ", " << w.max.z() << "]";
    throw auvlab::ConfigError(flag + " " + text + " is outside the workspace of scene '" + scene.name +
                              "', " + box.str() + " m");
  }
  return p_W;
}

/// A seed: a decimal whole number from 0 to 2^64 - 1. CLI11 would take "-1" and numbers past 64 bits
/// and wrap or saturate them into another seed; a seed given is the seed used, or an error.
CLI::Validator seedValidator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        errno = 0;
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos ||
            (std::strtoull(text.c_str(), nullptr, 10), errno == ERANGE))
          return "a seed is a whole number from 0 to 18446744073709551615, got '" + text + "'";
        return {};
      },
      "SEED");
}

/// A time budget or duration in seconds: finite and above zero.
CLI::Validator positiveSeconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v <= 0)
          return "must be a number of seconds above 0, got '" + text + "'";
        return {};
      },
      "SECONDS");
}

struct PlanOptions {
  std::string scene, planner = "rrtconnect", start, goal, out;
  double time_s = 1.0;
  std::uint64_t iterations = 0;  // > 0: the budget in planner iterations instead of time_s
  std::uint64_t seed = 1;
};

int plan(const PlanOptions& o, const std::vector<std::string>& overrides,
         const auvlab::PluginRegistry& registry) {
  const auvlab::SceneConfig scene = auvlab::loadScene(o.scene, overrides);
  auto assets = auvlab::SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
  auto planner = registry.makePlanner(
      o.planner, scene.agent.name == o.planner ? scene.agent.params : std::vector<auvlab::ParamValue>{},
      assets);
  auvlab::PlanningRequest request;
  request.start_W = parseWorkspacePoint(o.start, "--start", scene);
  request.goal_W = parseWorkspacePoint(o.goal, "--goal", scene);
  request.time_budget_s = o.time_s;
  request.iteration_budget = o.iterations;
  request.seed = o.seed;
  const auvlab::PlanResult r = planner->plan(request);
  fs::create_directories(o.out);
  std::ostringstream csv;
  csv << "x,y,z\n";
  for (const auto& p : r.path_W) csv << p.x() << ',' << p.y() << ',' << p.z() << '\n';
  auvlab::writeFileAtomic((fs::path(o.out) / "path.csv").string(), csv.str());
  nlohmann::json stats = {{"planner", o.planner},
                          {"solved", r.solved},
                          {"status", r.status},
                          {"time_s", r.planning_time_s},
                          {"first_solution_time_s", r.first_solution_time_s},
                          {"length_m", r.length_m},
                          {"min_clearance_m", r.min_clearance_m},
                          {"validity_checks", r.validity_checks},
                          {"waypoints", r.path_W.size()},
                          {"seed", o.seed},
                          {"git_revision", auvlab::gitRevision()}};
  auvlab::writeFileAtomic((fs::path(o.out) / "stats.json").string(), stats.dump(2) + "\n");
  std::cout << stats.dump() << "\n";
  return r.solved ? auvlab::kExitOk : auvlab::kExitNoSolution;
}

/// One subcommand: its options (owned by the closure) and what it does when given.
struct Command {
  CLI::App* cli = nullptr;
  std::function<int(auvlab::PluginRegistry&)> run;
};

/// Options shared by the subcommands (`--set` is repeated per subcommand, all into one list).
struct Common {
  std::vector<std::string> overrides;
  std::vector<std::string> plugin_libraries;
};

void addOverrides(CLI::App* cmd, Common& common) {
  cmd->add_option("--set", common.overrides, "override KEY.PATH=VALUE (repeatable)");
}

Command validateCommand(CLI::App& app, Common& common) {
  auto* cmd = app.add_subcommand("validate", "check scene files without running anything");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("scenes", *files, "scene files")->required();
  addOverrides(cmd, common);
  return {cmd, [files, &common](auvlab::PluginRegistry& r) { return validate(*files, common.overrides, r); }};
}

Command runCommand(CLI::App& app, Common& common) {
  auto* cmd = app.add_subcommand("run", "run episodes of an agent and write a run directory");
  auto run = std::make_shared<auvlab::RunOptions>();
  auto flags = std::make_shared<std::array<bool, 2>>();  // --no-trajectories, --quiet
  cmd->add_option("scene", run->scene_file, "scene file")->required();
  cmd->add_option("--agent", run->agent,
                  "agent: greedy, random, a planner alias or a plugin (default: the scene's)");
  cmd->add_option("--episodes", run->episodes, "number of episodes")->capture_default_str();
  cmd->add_option("--seed", run->seed, "run seed")->check(seedValidator())->capture_default_str();
  cmd->add_option("--out", run->out_dir, "run directory")->required();
  addOverrides(cmd, common);
  cmd->add_option("--supervisor", run->supervisor, "turn the fallback supervisor on with this planner");
  cmd->add_option("--checkpoint", run->checkpoint, "evaluate a learner checkpoint (folder or checkpoints/)");
  auto* resume = cmd->add_flag("--resume", run->resume, "continue a run directory that holds fewer episodes");
  cmd->add_flag("--overwrite", run->overwrite, "replace the results in the run directory")->excludes(resume);
  cmd->add_option("--first-episode", run->first_episode,
                  "run episodes FIRST .. --episodes - 1 only (one episode replayed alone)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-trajectories", (*flags)[0], "do not write per-step trajectories");
  cmd->add_flag("--quiet", (*flags)[1], "no progress lines");
  return {cmd, [run, flags, &common](auvlab::PluginRegistry& registry) {
            auvlab::installStopSignalHandlers();
            run->overrides = common.overrides;
            run->trajectories = !(*flags)[0];
            run->progress = !(*flags)[1];
            const auvlab::RunSummary s = auvlab::runJob(*run, registry);
            std::cout << "episodes " << s.episodes << "  success_rate " << s.success_rate
                      << "  collision_rate " << s.collision_rate << "  out_of_bounds_rate "
                      << s.out_of_bounds_rate << "  mean_return " << s.mean_return << "  mean_path_length_m "
                      << s.mean_path_length_m << "  intervention_rate " << s.intervention_rate
                      << "  env_steps_per_second " << s.env_steps_per_second << "\n";
            return auvlab::kExitOk;
          }};
}

Command trainCommand(CLI::App& app, Common& common) {
  auto* cmd = app.add_subcommand("train", "train a learner agent; write episodes.csv and checkpoints");
  auto train = std::make_shared<auvlab::TrainOptions>();
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("scene", train->scene_file, "scene file")->required();
  cmd->add_option("--agent", train->agent, "learner plugin alias (default: the scene's agent)");
  cmd->add_option("--episodes", train->episodes,
                  "episodes in all (with --resume: until the run holds this many)")
      ->capture_default_str();
  cmd->add_option("--seed", train->seed, "run seed")->check(seedValidator())->capture_default_str();
  cmd->add_option("--out", train->out_dir, "run directory")->required();
  cmd->add_option("--checkpoint-every", train->checkpoint_every, "episodes between checkpoints")
      ->check(CLI::Range(1, 1000000000))
      ->capture_default_str();
  cmd->add_option("--keep-checkpoints", train->keep_checkpoints,
                  "checkpoints kept, newest first (older ones are removed once a newer one is in place)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--checkpoint-at", train->checkpoint_at,
                  "also checkpoint after these episodes and keep those checkpoints (comma-separated)")
      ->delimiter(',');
  cmd->add_flag("--resume", train->resume, "continue from the latest checkpoint");
  cmd->add_option("--supervisor", train->supervisor,
                  "train through the fallback supervisor with this planner (the learner records the "
                  "executed action)");
  addOverrides(cmd, common);
  cmd->add_flag("--quiet", *quiet, "no progress lines");
  return {cmd, [train, quiet, &common](auvlab::PluginRegistry& registry) {
            auvlab::installStopSignalHandlers();
            train->overrides = common.overrides;
            train->progress = !*quiet;
            const auvlab::TrainSummary s = auvlab::trainJob(*train, registry);
            std::cout << "episodes " << s.episodes << "  success_rate_last100 " << s.success_rate_last100
                      << "  env_steps_per_second " << s.env_steps_per_second << "  updates_per_second "
                      << s.updates_per_second << "\n";
            return auvlab::kExitOk;
          }};
}

Command pluginsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("plugins", "list plugins and built-in agents with their parameters");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "machine-readable output");
  return {cmd, [json](auvlab::PluginRegistry& registry) { return listPlugins(registry, *json); }};
}

Command planCommand(CLI::App& app, Common& common) {
  auto* cmd = app.add_subcommand("plan", "plan a path between two points and write path.csv, stats.json");
  auto o = std::make_shared<PlanOptions>();
  cmd->add_option("scene", o->scene, "scene file")->required();
  cmd->add_option("--planner", o->planner, "planner alias")->capture_default_str();
  cmd->add_option("--start", o->start, "X,Y,Z (m, world)")->required();
  cmd->add_option("--goal", o->goal, "X,Y,Z (m, world)")->required();
  cmd->add_option("--time", o->time_s, "time budget (s)")->check(positiveSeconds())->capture_default_str();
  cmd->add_option(
         "--iterations", o->iterations,
         "budget in planner iterations instead of --time (the plan then repeats exactly under any load)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{100000000}));
  cmd->add_option("--seed", o->seed, "seed")->check(seedValidator())->capture_default_str();
  cmd->add_option("--out", o->out, "output directory")->required();
  addOverrides(cmd, common);
  return {cmd,
          [o, &common](auvlab::PluginRegistry& registry) { return plan(*o, common.overrides, registry); }};
}

/// bench-planners' options as given on the command line (the query defaults come from the scene).
struct BenchOptions {
  std::string scene, planners = "rrtconnect,rrtstar,prmstar,bitstar,informed_rrtstar", out, start, goal;
  auvlab::PlannerBenchmarkOptions bench;
};

Command benchPlannersCommand(CLI::App& app, Common& common) {
  auto* cmd =
      app.add_subcommand("bench-planners", "benchmark planners on one query; write OMPL's log format");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("scene", o->scene, "scene file")->required();
  cmd->add_option("--planners", o->planners, "comma-separated planner aliases")->capture_default_str();
  cmd->add_option("--runs", o->bench.runs, "runs per planner")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--time", o->bench.time_s, "time budget per run (s)")
      ->check(positiveSeconds())
      ->capture_default_str();
  cmd->add_option("--start", o->start, "X,Y,Z (default: the AUV's start)");
  cmd->add_option("--goal", o->goal, "X,Y,Z (default: the far corner of the target spawn box)");
  cmd->add_option("--seed", o->bench.seed, "seed of the first run")
      ->check(seedValidator())
      ->capture_default_str();
  cmd->add_flag("--first-solution", o->bench.stop_at_first_solution, "stop each run at its first solution");
  cmd->add_option("--out", o->out, "log file (FILE.log)")->required();
  addOverrides(cmd, common);
  return {cmd, [o, &common](auvlab::PluginRegistry& registry) {
            const auvlab::SceneConfig scene = auvlab::loadScene(o->scene, common.overrides);
            auvlab::PlannerBenchmarkOptions bench = o->bench;
            std::stringstream list(o->planners);
            for (std::string p; std::getline(list, p, ',');)
              if (!p.empty()) bench.planners.push_back(p);
            bench.start_W = o->start.empty() ? auvlab::defaultBenchmarkStart(scene)
                                             : parseWorkspacePoint(o->start, "--start", scene);
            bench.goal_W = o->goal.empty() ? auvlab::defaultBenchmarkGoal(scene)
                                           : parseWorkspacePoint(o->goal, "--goal", scene);
            std::cout << auvlab::benchmarkPlannersOnScene(scene, registry, bench, o->out);
            return auvlab::kExitOk;
          }};
}

/// `experiment FILE --check`: the cells and their stages, the seeds each uses; nothing runs.
int listExperimentCells(const auvlab::ExperimentOptions& e, const auvlab::PluginRegistry& registry) {
  const auto config = auvlab::loadExperiment(e.file, registry);
  const auto cells = auvlab::experimentCells(config, registry, e.out_dir);
  if (!e.out_dir.empty()) auvlab::checkExperimentDirectory(e, config, cells);
  for (const auto& c : cells) {
    std::cout << c.id();
    if (c.learner && c.trains_with.empty())
      std::cout << "  train " << c.train_episodes << " (seed " << c.seed << ") + ";
    else
      std::cout << "  ";
    std::cout << "eval " << config.eval_episodes << " (seed " << c.eval_seed << ")";
    for (int b : c.eval_at) std::cout << (b == c.eval_at.front() ? " at " : ", ") << b;
    if (!c.eval_at.empty()) std::cout << " and " << c.train_episodes << " episodes";
    if (!c.trains_with.empty()) std::cout << " (the training of " << c.trains_with << ")";
    std::cout << "\n";
  }
  std::cout << e.file << ": ok (" << cells.size() << " cells)\n";
  return auvlab::kExitOk;
}

/// `experiment FILE --dry-run` (local backend) and after a Slurm dry run: the estimated cost.
int estimateExperiment(const auvlab::ExperimentOptions& e, const auvlab::PluginRegistry& registry,
                       const std::string& rates, int cores) {
  const auto config = auvlab::loadExperiment(e.file, registry);
  const auto cells = auvlab::experimentCells(config, registry, e.out_dir.empty() ? "DIR" : e.out_dir);
  std::cout << auvlab::gridCostEstimate(config, cells,
                                        rates.empty() ? auvlab::defaultRatesFile(e.file) : rates, cores);
  return auvlab::kExitOk;
}

Command experimentCommand(CLI::App& app, Common& common) {
  auto* cmd = app.add_subcommand("experiment",
                                 "run every cell of an experiment file (scenes x agents x seeds); resumable");
  struct Options {
    auvlab::ExperimentOptions experiment;
    auvlab::SlurmOptions slurm;
    std::string backend = "local", cell, rates;
    bool status = false, json = false, quiet = false, check = false, measure = false, from_cells = false;
    int rate_episodes = 10;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("file", o->experiment.file, "experiment file (experiments/*.yaml); with --status, DIR")
      ->required();
  cmd->add_option("--out", o->experiment.out_dir, "experiment directory");
  cmd->add_option("--jobs", o->experiment.jobs, "local backend: cells in parallel (default: cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--backend", o->backend, "local (child processes) or slurm (a job array)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  cmd->add_option("--slurm-arg", o->slurm.sbatch_args,
                  "an sbatch option for every job, as --slurm-arg=--partition=P (repeatable)");
  cmd->add_option("--max-parallel", o->slurm.max_parallel, "slurm: array tasks at once (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag(
      "--dry-run", o->slurm.dry_run,
      "print the estimated core-hours (slurm: and the batch scripts and sbatch commands); run nothing");
  cmd->add_flag(
      "--measure-rates", o->measure,
      "measure every agent's training and evaluation rate for --dry-run's estimate (runs under --out)");
  cmd->add_flag(
      "--rates-from-cells", o->from_cells,
      "take every agent's rates for --dry-run's estimate from the finished cells of the grid in --out");
  cmd->add_option("--rate-episodes", o->rate_episodes, "--measure-rates: training episodes per probe")
      ->capture_default_str();
  cmd->add_option("--rates", o->rates, "the rates file (default: rates.json beside FILE)");
  cmd->add_option("--cell", o->cell, "run this one cell (the entry point both backends start)")
      ->check(
          [](const std::string& id) { return id.empty() ? std::string("names no cell") : std::string(); });
  cmd->add_flag("--status", o->status, "show the cells of the experiment directory FILE");
  cmd->add_flag("--json", o->json, "with --status: machine-readable output");
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->add_flag("--check", o->check, "validate the file and list the cells; run nothing");
  return {cmd, [o, &common](auvlab::PluginRegistry& registry) {
            auvlab::ExperimentOptions& e = o->experiment;
            if (o->status) {
              std::cout << auvlab::formatExperimentStatus(e.file, auvlab::experimentStatus(e.file), o->json);
              return auvlab::kExitOk;
            }
            e.progress = !o->quiet;
            e.plugin_libraries = common.plugin_libraries;
            if (o->check) return listExperimentCells(e, registry);  // cell ids do not depend on DIR
            const int cores = e.jobs > 0 ? e.jobs : static_cast<int>(std::thread::hardware_concurrency());
            if (o->slurm.dry_run && o->backend == "local")
              return estimateExperiment(e, registry, o->rates, cores);
            if (o->from_cells) {
              const std::string rates = o->rates.empty() ? auvlab::defaultRatesFile(e.file) : o->rates;
              return auvlab::ratesFromCells(e, auvlab::loadExperiment(e.file, registry), registry, rates);
            }
            if (o->measure) {
              auvlab::installStopSignalHandlers();
              const std::string rates = o->rates.empty() ? auvlab::defaultRatesFile(e.file) : o->rates;
              return auvlab::measureAgentRates(e, auvlab::loadExperiment(e.file, registry), registry, rates,
                                               o->rate_episodes);
            }
            if (e.out_dir.empty()) throw auvlab::ConfigError("experiment: --out DIR is required");
            if (!o->cell.empty()) {
              auvlab::installStopSignalHandlers();
              return auvlab::runExperimentCell(e, o->cell, registry);
            }
            if (o->backend == "slurm") {
              const int code = auvlab::submitExperimentToSlurm(e, o->slurm, registry);
              const std::string rates = o->rates.empty() ? auvlab::defaultRatesFile(e.file) : o->rates;
              if (o->slurm.dry_run && auvlab::pathKind(rates) == auvlab::PathKind::File)
                estimateExperiment(e, registry, rates, cores);
              return code;
            }
            return auvlab::runExperiment(e, registry) == 0 ? auvlab::kExitOk : auvlab::kExitCellsFailed;
          }};
}

Command reportCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("report", "write DIR/report/ (figures, report.md, report.html) for an experiment");
  auto report = std::make_shared<auvlab::ReportOptions>();
  cmd->add_option("dir", report->experiment_dir, "experiment directory")->required();
  return {cmd, [report](auvlab::PluginRegistry&) {
            auvlab::writeReport(*report);
            return auvlab::kExitOk;
          }};
}

/// `auvlab tune`'s options, as given.
struct TuneOptions {
  std::string scene, agent, out, eval_at, search;
  int trials = 16, episodes = 0, eval_episodes = 20, jobs = 0, startup_trials = 5, warmup = -1;
  int sampler_seed = 1;
  std::uint64_t train_seed = auvlab::kTuningTrainSeedFirst, eval_seed = auvlab::kTuningEvalSeed;
  bool resume = false, keep_checkpoints = false;
};

/// Refuses seeds outside the tuning range, or one seed for both roles.
void checkTuneSeeds(const TuneOptions& o) {
  const std::vector<std::pair<std::string, std::uint64_t>> seeds = {{"--train-seed", o.train_seed},
                                                                    {"--eval-seed", o.eval_seed}};
  for (const auto& [flag, seed] : seeds)
    if (!auvlab::isTuningSeed(seed))
      throw auvlab::ConfigError("tune: " + flag + " " + std::to_string(seed) +
                                " is outside the tuning seeds " + auvlab::tuningSeedRange() +
                                " (auvlab/app/seed_roles.h, docs/tuning.md)");
  if (o.train_seed == o.eval_seed)
    throw auvlab::ConfigError("tune: --train-seed and --eval-seed are both " + std::to_string(o.eval_seed) +
                              ": the evaluation episodes would be training episodes");
}

/// The driver's command line: Debian's /usr/bin/python3 (with python3-optuna) running the tune script.
std::vector<std::string> tuneDriverArgs(const TuneOptions& o, const Common& common) {
  std::string script;
  if (const char* env = std::getenv("AUVLAB_TUNE_SCRIPT")) script = env;
  if (script.empty()) script = (fs::path(auvlab::dataDir()) / "tune" / "auvlab_tune.py").string();
  if (!fs::exists(script))
    throw std::runtime_error("tune: " + script + " not found (set AUVLAB_TUNE_SCRIPT)");
  std::vector<std::string> args = {"/usr/bin/python3", script, "--auvlab", auvlab::auvlabBinary()};
  args.insert(args.end(), {o.scene, "--agent", o.agent, "--out", o.out});
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--trials", std::to_string(o.trials)},
           {"--episodes", std::to_string(o.episodes)},
           {"--eval-episodes", std::to_string(o.eval_episodes)},
           {"--train-seed", std::to_string(o.train_seed)},
           {"--eval-seed", std::to_string(o.eval_seed)},
           {"--sampler-seed", std::to_string(o.sampler_seed)},
           {"--startup-trials", std::to_string(o.startup_trials)},
           {"--tuning-seeds",
            std::to_string(auvlab::kTuningSeedFirst) + "," + std::to_string(auvlab::kTuningSeedLast)}})
    args.insert(args.end(), {flag, value});
  if (!o.eval_at.empty()) args.insert(args.end(), {"--eval-at", o.eval_at});
  if (o.jobs > 0) args.insert(args.end(), {"--jobs", std::to_string(o.jobs)});
  if (o.warmup >= 0) args.insert(args.end(), {"--warmup-episodes", std::to_string(o.warmup)});
  if (!o.search.empty()) args.insert(args.end(), {"--search", o.search});
  if (o.resume) args.push_back("--resume");
  if (o.keep_checkpoints) args.push_back("--keep-checkpoints");
  for (const auto& lib : common.plugin_libraries)
    args.insert(args.end(), {"--plugin", fs::absolute(lib).string()});
  for (const auto& ov : common.overrides) args.insert(args.end(), {"--set", ov});
  return args;
}

/// A study records its scene's path and overrides, not the file's contents: --resume refuses a scene
/// that resolves to another world than its trials ran (a trial's train/config.yaml, on the keys both
/// hold), as an edit of the file or of one it includes would mix two worlds' trials.
void checkStudyWorld(const TuneOptions& o, const auvlab::SceneConfig& scene) {
  const fs::path trials = fs::path(o.out) / "trials";
  std::error_code ec;
  std::vector<fs::path> ran;
  for (fs::directory_iterator it(trials, ec), end; !ec && it != end; it.increment(ec))
    if (auvlab::pathKind(it->path() / "train" / "config.yaml") == auvlab::PathKind::File)
      ran.push_back(it->path() / "train" / "config.yaml");
  if (ran.empty()) return;
  const fs::path first = *std::min_element(ran.begin(), ran.end());
  if (const std::string d = auvlab::worldDifference(first, YAML::Load(auvlab::resolvedSceneYaml(scene)));
      !d.empty())
    throw auvlab::ConfigError(auvlab::SourceLocation{o.scene, 0, 0},
                              "tune --resume: not the world the study's trials ran (" + d + ", " +
                                  first.string() +
                                  "): the scene file, or one it includes, changed since; a study keeps its "
                                  "settings (restore the file, or use another --out)");
}

/// Becomes the driver (execv); returns only by throwing when it cannot.
[[noreturn]] void execTuneDriver(std::vector<std::string> args) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  // The stop signals are blocked here (stop_signal.h) and a blocked mask survives exec: unblock.
  sigset_t stops;
  sigemptyset(&stops);
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&stops, sig);
  pthread_sigmask(SIG_UNBLOCK, &stops, nullptr);
  ::execv(args.front().c_str(), argv.data());
  throw std::runtime_error("tune: cannot start " + args.front() + ": " + std::strerror(errno));
}

/// `auvlab tune`: an Optuna study of a learner's declared search space on the tuning seeds
/// (docs/tuning.md). This process checks the scene, the learner and the seeds, then becomes the driver,
/// tools/tune/auvlab_tune.py under Debian's /usr/bin/python3 (found as the report script is, or
/// $AUVLAB_TUNE_SCRIPT): an exec, so that a stop signal sent to this pid reaches the driver, which stops
/// its trials' processes at their next safe point.
Command tuneCommand(CLI::App& app, Common& common) {
  auto* cmd = app.add_subcommand(
      "tune", "tune a learner's declared parameters with Optuna on the tuning seeds; resumable");
  auto o = std::make_shared<TuneOptions>();
  cmd->add_option("scene", o->scene, "scene file")->required();
  cmd->add_option("--agent", o->agent, "learner plugin alias")->required();
  cmd->add_option("--trials", o->trials,
                  "trials of the study in all (with --resume: until it holds this many)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "training episodes of a trial")
      ->check(CLI::Range(1, 100000000))
      ->required();
  cmd->add_option("--eval-at", o->eval_at,
                  "training episodes after which a trial is evaluated and may be pruned, comma-separated "
                  "(default: a quarter, half, three quarters and all of --episodes)");
  cmd->add_option("--eval-episodes", o->eval_episodes, "greedy evaluation episodes per evaluation")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--jobs", o->jobs, "trials run at a time (default: the number of cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--out", o->out, "study directory")->required();
  cmd->add_flag("--resume", o->resume,
                "continue the study in the directory (a trial that was running reruns)");
  cmd->add_option("--search", o->search,
                  "comma-separated parameters to search (default: every one the learner declares searched)");
  cmd->add_option("--train-seed", o->train_seed, "run seed of every trial's training (the tuning range)")
      ->check(seedValidator())
      ->capture_default_str();
  cmd->add_option("--eval-seed", o->eval_seed, "run seed of every trial's evaluations (the tuning range)")
      ->check(seedValidator())
      ->capture_default_str();
  cmd->add_option("--sampler-seed", o->sampler_seed, "seed of the TPE sampler")
      ->check(CLI::Range(0, 2000000000))
      ->capture_default_str();
  cmd->add_option("--startup-trials", o->startup_trials,
                  "trials before TPE models the results and before the median pruner prunes")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--warmup-episodes", o->warmup,
                  "training episodes before which no trial is pruned (default: a third of --episodes)")
      ->check(CLI::Range(0, 100000000));
  cmd->add_flag("--keep-checkpoints", o->keep_checkpoints,
                "keep every trial's checkpoints (default: removed once the trial is over)");
  addOverrides(cmd, common);
  return {cmd, [o, &common](auvlab::PluginRegistry& registry) -> int {
            const auto scene = auvlab::loadScene(o->scene, common.overrides);  // bad: exit 2 at FILE:LINE
            registry.require(o->agent, auvlab::PluginKind::Learner);
            checkTuneSeeds(*o);
            if (o->resume) checkStudyWorld(*o, scene);
            execTuneDriver(tuneDriverArgs(*o, common));
          }};
}

Command viewCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "view", "write a self-contained 3-D replay page (HTML) of one episode of a run directory");
  auto view = std::make_shared<auvlab::EpisodeViewOptions>();
  auto json_only = std::make_shared<bool>(false);
  cmd->add_option("dir", view->run_dir, "run directory (of `auvlab run`)")->required();
  cmd->add_option("--episode", view->episode, "episode index")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--out", view->html_out, "page to write (default: DIR/views/episode_NNNNN.html)");
  cmd->add_option("--json", view->json_out, "also write the episode's data (the page's input) as JSON");
  cmd->add_flag("--json-only", *json_only, "with --json: write no page");
  return {cmd, [view, json_only](auvlab::PluginRegistry&) {
            if (*json_only && view->json_out.empty())
              throw auvlab::ConfigError("view: --json-only needs --json FILE");
            view->html = !*json_only;
            for (const auto& path : auvlab::writeEpisodeView(*view)) std::cout << "wrote " << path << "\n";
            return auvlab::kExitOk;
          }};
}

Command schemaCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("schema", "print the scene file reference (Markdown table of every key)");
  return {cmd, [](auvlab::PluginRegistry&) {
            std::cout << auvlab::sceneReferenceMarkdown();
            return auvlab::kExitOk;
          }};
}

Command regressCommand(CLI::App& app, Common& common) {
  auto* cmd =
      app.add_subcommand("regress", "collision-regression suites: --record a baseline, --check against it");
  struct Options {
    auvlab::RegressOptions regress;
    std::string record, check;
    bool list = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("suite", o->regress.suite_file, "suite file (YAML)")->required();
  auto* record = cmd->add_option("--record", o->record, "run every case and write the record into DIR");
  cmd->add_option("--check", o->check, "rerun every case and compare with the record in DIR")
      ->excludes(record);
  cmd->add_option("--work", o->regress.work_dir, "--check: where the cases rerun (default: DIR.check)");
  cmd->add_option("--junit", o->regress.junit_file, "--check: also write the verdicts as JUnit XML");
  auto* only = cmd->add_option("--case", o->regress.only_cases, "only this case (repeatable)");
  auto* jobs = cmd->add_option("--jobs", o->regress.jobs, "cases run in parallel")
                   ->check(CLI::Range(1, 1024))
                   ->capture_default_str();
  auto* list = cmd->add_flag("--list", o->list, "print the suite's case names, one per line (for ctest)");
  for (CLI::Option* other : {record, cmd->get_option("--check"), cmd->get_option("--work"),
                             cmd->get_option("--junit"), only, jobs})
    list->excludes(other);
  return {cmd, [o, &common](auvlab::PluginRegistry& registry) {
            auvlab::RegressOptions& r = o->regress;
            r.plugin_libraries = common.plugin_libraries;
            if (o->list) {
              for (const auto& name : auvlab::regressionCaseNames(r.suite_file)) std::cout << name << "\n";
              return auvlab::kExitOk;
            }
            if (o->record.empty() == o->check.empty())
              throw auvlab::ConfigError("regress: give --record DIR or --check DIR");
            auvlab::installStopSignalHandlers();
            r.record_dir = o->record.empty() ? o->check : o->record;
            return o->record.empty() ? auvlab::checkRegressionSuite(r, registry)
                                     : auvlab::recordRegressionSuite(r, registry);
          }};
}

/// The command line: parse, then run the subcommand given; every error it expects becomes its exit code.
/// A command's exit code, or 2 when what it printed did not all reach stdout (a full disk, a closed
/// pipe): `auvlab plugins --json > f` must not exit 0 with f cut short.
int checkedStdout(int code) {
  std::cout.flush();
  if (std::cout) return code;
  std::cerr << "error: the output could not be written to stdout: " << std::strerror(errno) << "\n";
  return auvlab::kExitBadInput;
}

int runCommandLine(int argc, char** argv) {
  CLI::App app{"auvlab: collision-aware planning and learning for AUVs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("auvlab ") + AUVLAB_ABI_VERSION + " (revision " +
                                        auvlab::gitRevision() + ")\nplugin ABI tag: " + AUVLAB_ABI_TAG);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();
  Common common;
  app.add_option("--plugin", common.plugin_libraries, "load this plugin library first (repeatable)");
  const std::vector<Command> commands = {validateCommand(app, common),
                                         runCommand(app, common),
                                         pluginsCommand(app),
                                         planCommand(app, common),
                                         trainCommand(app, common),
                                         benchPlannersCommand(app, common),
                                         experimentCommand(app, common),
                                         tuneCommand(app, common),
                                         reportCommand(app),
                                         viewCommand(app),
                                         schemaCommand(app),
                                         regressCommand(app, common)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? auvlab::kExitOk : auvlab::kExitBadInput;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S] %v");

  try {
    auvlab::PluginRegistry registry;
    for (const auto& lib : common.plugin_libraries) registry.loadLibrary(lib);
    for (const Command& c : commands)
      if (*c.cli) return checkedStdout(c.run(registry));
  } catch (const auvlab::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return auvlab::kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave (or one under it, such as --out) that the system refuses: not a bug.
    std::cerr << "error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return auvlab::kExitBadInput;
  } catch (const auvlab::Interrupted& e) {
    std::cerr << "stopped: " << e.what() << "\n";
    return auvlab::kExitInterrupted;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return auvlab::kExitInternalError;
  }
  return auvlab::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  auvlab::takeStopSignalsOnOwnThread();  // before any library starts a thread (stop_signal.h says why)
  try {
    return runCommandLine(argc, argv);
  } catch (...) {  // not a std::exception (runCommandLine reports those): a bug
    return auvlab::kExitInternalError;
  }
}
