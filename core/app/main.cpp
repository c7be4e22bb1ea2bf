// The `auvlab` command line. CLI11 is included only here (it costs seconds per file that includes it).
// Exit codes: common/error.h (0 ok, 1 internal error, 2 bad input, 3 `plan` found no path, 4 an
// experiment cell failed, 5 stopped by a signal at a resumable point).

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvlab/agents/supervisor.h"
#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/planning/planner.h"
#include "auvlab/planning/planner_benchmark.h"
#include "auvlab/plugin/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/episode_view.h"
#include "auvlab/run/experiment.h"
#include "auvlab/run/experiment_status.h"
#include "auvlab/run/report.h"
#include "auvlab/run/slurm_backend.h"
#include "auvlab/run/trainer.h"
#include "auvlab/scene/scene_loader.h"

namespace {
namespace fs = std::filesystem;

int validate(const std::vector<std::string>& files, const std::vector<std::string>& overrides,
             const auvlab::PluginRegistry& registry) {
  int bad = 0;
  for (const auto& f : files) {
    try {
      const auvlab::SceneConfig scene = auvlab::loadScene(f, overrides);
      // The agent and backends a scene names must exist, with valid parameters.
      auvlab::ParamSet(registry.agentParams(scene.agent.name), scene.agent.params,
                       "agent '" + scene.agent.name + "'");
      registry.require(scene.collision.backend, auvlab::PluginKind::CollisionBackend);
      if (scene.supervisor.enabled) {
        registry.require(scene.supervisor.planner, auvlab::PluginKind::Planner);
        auvlab::warnSupervisorPreconditions(scene, overrides);
      }
      // Every mesh loads and is usable (finite, valid indices, a surface, sane bounds).
      auvlab::SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
      std::cout << f << ": ok (" << scene.name << ", " << scene.obstacles.size() << " obstacles, "
                << scene.targets.count << " targets, " << scene.observation.preset << " features)\n";
    } catch (const auvlab::ConfigError& e) {
      std::cerr << e.what() << "\n";
      ++bad;
    }
  }
  return bad ? auvlab::kExitBadInput : 0;
}

int listPlugins(const auvlab::PluginRegistry& registry, bool json) {
  const_cast<auvlab::PluginRegistry&>(registry).loadAll();
  nlohmann::json out;
  out["plugins"] = nlohmann::json::array();
  for (const auvlab::PluginInfo* p : registry.all()) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& d : p->params)
      params.push_back({{"name", d.name},
                        {"type", d.typeName()},
                        {"default", d.default_value},
                        {"min", d.min},
                        {"max", d.max},
                        {"choices", d.choices},
                        {"doc", d.doc}});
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
    for (const auto& d : p["params"])
      std::cout << "    - " << d["name"].get<std::string>() << " (" << d["type"].get<std::string>()
                << ", default " << d["default"].get<std::string>() << "): " << d["doc"].get<std::string>()
                << "\n";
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
  if (!(ss >> p.x() >> comma >> p.y() >> comma >> p.z()) || !ss.eof())
    throw auvlab::ConfigError(flag + " must be X,Y,Z in metres, got '" + text + "'");
  return p;
}

struct PlanOptions {
  std::string scene, planner = "rrtconnect", start, goal, out;
  double time_s = 1.0;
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
  request.start_W = parsePoint(o.start, "--start");
  request.goal_W = parsePoint(o.goal, "--goal");
  request.time_budget_s = o.time_s;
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

}  // namespace

int experimentCommand(auvlab::ExperimentOptions& o, const auvlab::SlurmOptions& slurm,
                      const std::string& backend, const std::string& cell, bool status, bool json, bool check,
                      bool quiet, const std::vector<std::string>& plugin_libraries,
                      const auvlab::PluginRegistry& registry) {
  if (status) {
    std::cout << auvlab::formatExperimentStatus(o.file, auvlab::experimentStatus(o.file), json);
    return auvlab::kExitOk;
  }
  if (o.out_dir.empty()) throw auvlab::ConfigError("experiment: --out DIR is required");
  o.progress = !quiet;
  o.plugin_libraries = plugin_libraries;
  if (check) {
    const auto config = auvlab::loadExperiment(o.file, registry);
    const auto cells = auvlab::experimentCells(config, registry, o.out_dir);
    for (const auto& c : cells)
      std::cout << c.id() << (c.learner ? "  train " + std::to_string(c.train_episodes) + " + " : "  ")
                << "eval " << config.eval_episodes << "\n";
    std::cout << o.file << ": ok (" << cells.size() << " cells)\n";
    return auvlab::kExitOk;
  }
  if (!cell.empty()) {
    auvlab::installStopSignalHandlers();
    return auvlab::runExperimentCell(o, cell, registry);
  }
  if (backend == "slurm") return auvlab::submitExperimentToSlurm(o, slurm, registry);
  return auvlab::runExperiment(o, registry) == 0 ? auvlab::kExitOk : auvlab::kExitCellsFailed;
}

int main(int argc, char** argv) {
  CLI::App app{"auvlab: collision-aware planning and learning for AUVs"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();
  std::vector<std::string> plugin_libraries;
  app.add_option("--plugin", plugin_libraries, "load this plugin library first (repeatable)");

  std::vector<std::string> overrides;

  auto* validate_cmd = app.add_subcommand("validate", "check scene files without running anything");
  std::vector<std::string> validate_files;
  validate_cmd->add_option("scenes", validate_files, "scene files")->required();
  validate_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");

  auto* run_cmd = app.add_subcommand("run", "run episodes of an agent and write a run directory");
  auvlab::RunOptions run;
  run_cmd->add_option("scene", run.scene_file, "scene file")->required();
  run_cmd->add_option("--agent", run.agent,
                      "agent: greedy, random, a planner alias or a plugin (default: the scene's)");
  run_cmd->add_option("--episodes", run.episodes, "number of episodes")->capture_default_str();
  run_cmd->add_option("--seed", run.seed, "run seed")->capture_default_str();
  run_cmd->add_option("--out", run.out_dir, "run directory")->required();
  run_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");
  run_cmd->add_option("--supervisor", run.supervisor, "turn the fallback supervisor on with this planner");
  run_cmd->add_option("--checkpoint", run.checkpoint,
                      "evaluate a learner checkpoint (folder or checkpoints/)");
  run_cmd->add_flag("--resume", run.resume, "continue a run directory that holds fewer episodes");
  run_cmd->add_flag("--overwrite", run.overwrite, "replace the results in the run directory");
  bool no_trajectories = false;
  run_cmd->add_flag("--no-trajectories", no_trajectories, "do not write per-step trajectories");
  bool quiet = false;
  run_cmd->add_flag("--quiet", quiet, "no progress lines");

  auto* plugins_cmd = app.add_subcommand("plugins", "list plugins and built-in agents with their parameters");
  bool plugins_json = false;
  plugins_cmd->add_flag("--json", plugins_json, "machine-readable output");

  auto* plan_cmd =
      app.add_subcommand("plan", "plan a path between two points and write path.csv, stats.json");
  PlanOptions plan_options;
  plan_cmd->add_option("scene", plan_options.scene, "scene file")->required();
  plan_cmd->add_option("--planner", plan_options.planner, "planner alias")->capture_default_str();
  plan_cmd->add_option("--start", plan_options.start, "X,Y,Z (m, world)")->required();
  plan_cmd->add_option("--goal", plan_options.goal, "X,Y,Z (m, world)")->required();
  plan_cmd->add_option("--time", plan_options.time_s, "time budget (s)")->capture_default_str();
  plan_cmd->add_option("--seed", plan_options.seed, "seed")->capture_default_str();
  plan_cmd->add_option("--out", plan_options.out, "output directory")->required();
  plan_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");

  auto* train_cmd = app.add_subcommand("train", "train a learner agent; write episodes.csv and checkpoints");
  auvlab::TrainOptions train;
  train_cmd->add_option("scene", train.scene_file, "scene file")->required();
  train_cmd->add_option("--agent", train.agent, "learner plugin alias (default: the scene's agent)");
  train_cmd
      ->add_option("--episodes", train.episodes,
                   "episodes in all (with --resume: until the run holds this many)")
      ->capture_default_str();
  train_cmd->add_option("--seed", train.seed, "run seed")->capture_default_str();
  train_cmd->add_option("--out", train.out_dir, "run directory")->required();
  train_cmd->add_option("--checkpoint-every", train.checkpoint_every, "episodes between checkpoints")
      ->capture_default_str();
  train_cmd
      ->add_option("--keep-checkpoints", train.keep_checkpoints,
                   "checkpoints kept, newest first (older ones are removed once a newer one is in place)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  train_cmd->add_flag("--resume", train.resume, "continue from the latest checkpoint");
  train_cmd->add_option("--supervisor", train.supervisor,
                        "train through the fallback supervisor with this planner (the learner records the "
                        "executed action)");
  train_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");
  bool train_quiet = false;
  train_cmd->add_flag("--quiet", train_quiet, "no progress lines");

  auto* bench_cmd =
      app.add_subcommand("bench-planners", "benchmark planners on one query; write OMPL's log format");
  std::string bench_scene, bench_planners = "rrtconnect,rrtstar,prmstar,bitstar,informed_rrtstar", bench_out;
  std::string bench_start, bench_goal;
  auvlab::PlannerBenchmarkOptions bench;
  bench_cmd->add_option("scene", bench_scene, "scene file")->required();
  bench_cmd->add_option("--planners", bench_planners, "comma-separated planner aliases")
      ->capture_default_str();
  bench_cmd->add_option("--runs", bench.runs, "runs per planner")->capture_default_str();
  bench_cmd->add_option("--time", bench.time_s, "time budget per run (s)")->capture_default_str();
  bench_cmd->add_option("--start", bench_start, "X,Y,Z (default: the AUV's start)");
  bench_cmd->add_option("--goal", bench_goal, "X,Y,Z (default: the far corner of the target spawn box)");
  bench_cmd->add_option("--seed", bench.seed, "seed of the first run")->capture_default_str();
  bench_cmd->add_flag("--first-solution", bench.stop_at_first_solution,
                      "stop each run at its first solution");
  bench_cmd->add_option("--out", bench_out, "log file (FILE.log)")->required();
  bench_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");

  auto* experiment_cmd = app.add_subcommand(
      "experiment", "run every cell of an experiment file (scenes x agents x seeds); resumable");
  auvlab::ExperimentOptions experiment;
  experiment_cmd
      ->add_option("file", experiment.file, "experiment file (experiments/*.yaml); with --status, DIR")
      ->required();
  experiment_cmd->add_option("--out", experiment.out_dir, "experiment directory");
  experiment_cmd->add_option("--jobs", experiment.jobs, "local backend: cells in parallel (default: cores)");
  std::string experiment_backend = "local";
  experiment_cmd
      ->add_option("--backend", experiment_backend, "local (child processes) or slurm (a job array)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  auvlab::SlurmOptions slurm;
  experiment_cmd->add_option("--slurm-arg", slurm.sbatch_args,
                             "an sbatch option for every job, as --slurm-arg=--partition=P (repeatable)");
  experiment_cmd->add_option("--max-parallel", slurm.max_parallel, "slurm: array tasks at once (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  experiment_cmd->add_flag("--dry-run", slurm.dry_run,
                           "slurm: print the batch scripts and sbatch commands only");
  std::string experiment_cell;
  experiment_cmd->add_option("--cell", experiment_cell,
                             "run this one cell (the entry point both backends start)");
  bool experiment_status = false, experiment_json = false;
  experiment_cmd->add_flag("--status", experiment_status, "show the cells of the experiment directory FILE");
  experiment_cmd->add_flag("--json", experiment_json, "with --status: machine-readable output");
  bool experiment_quiet = false;
  experiment_cmd->add_flag("--quiet", experiment_quiet, "no progress lines");
  bool experiment_check = false;
  experiment_cmd->add_flag("--check", experiment_check, "validate the file and list the cells; run nothing");

  auto* report_cmd =
      app.add_subcommand("report", "write DIR/report/ (figures, report.md, report.html) for an experiment");
  auvlab::ReportOptions report;
  report_cmd->add_option("dir", report.experiment_dir, "experiment directory")->required();

  auto* view_cmd = app.add_subcommand(
      "view", "write a self-contained 3-D replay page (HTML) of one episode of a run directory");
  auvlab::EpisodeViewOptions view;
  view_cmd->add_option("dir", view.run_dir, "run directory (of `auvlab run`)")->required();
  view_cmd->add_option("--episode", view.episode, "episode index")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  view_cmd->add_option("--out", view.html_out, "page to write (default: DIR/views/episode_NNNNN.html)");
  view_cmd->add_option("--json", view.json_out, "also write the episode's data (the page's input) as JSON");
  bool view_json_only = false;
  view_cmd->add_flag("--json-only", view_json_only, "with --json: write no page");

  auto* schema_cmd =
      app.add_subcommand("schema", "print the scene file reference (Markdown table of every key)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : auvlab::kExitBadInput;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S] %v");

  try {
    auvlab::PluginRegistry registry;
    for (const auto& lib : plugin_libraries) registry.loadLibrary(lib);
    if (*validate_cmd) return validate(validate_files, overrides, registry);
    if (*schema_cmd) {
      std::cout << auvlab::markdownReference<auvlab::SceneConfig>();
      return 0;
    }
    if (*plugins_cmd) return listPlugins(registry, plugins_json);
    if (*plan_cmd) return plan(plan_options, overrides, registry);
    if (*train_cmd) {
      auvlab::installStopSignalHandlers();
      train.overrides = overrides;
      train.progress = !train_quiet;
      const auvlab::TrainSummary s = auvlab::trainJob(train, registry);
      std::cout << "episodes " << s.episodes << "  success_rate_last100 " << s.success_rate_last100
                << "  env_steps_per_second " << s.env_steps_per_second << "  updates_per_second "
                << s.updates_per_second << "\n";
      return 0;
    }
    if (*bench_cmd) {
      const auvlab::SceneConfig scene = auvlab::loadScene(bench_scene, overrides);
      auto assets = auvlab::SceneAssets::build(scene, registry.collisionFactory(scene.collision.backend));
      std::stringstream list(bench_planners);
      for (std::string p; std::getline(list, p, ',');)
        if (!p.empty()) bench.planners.push_back(p);
      for (const auto& p : bench.planners) registry.require(p, auvlab::PluginKind::Planner);
      bench.start_W = bench_start.empty() ? scene.auv.start.position : parsePoint(bench_start, "--start");
      bench.goal_W = bench_goal.empty()
                         ? auvlab::Vec3(scene.targets.spawn_max.x(), scene.targets.spawn_max.y(),
                                        0.5 * (scene.targets.spawn_min.z() + scene.targets.spawn_max.z()))
                         : parsePoint(bench_goal, "--goal");
      bench.experiment = scene.name;
      const auto results = auvlab::benchmarkPlanners(registry, assets, bench, bench_out);
      for (std::size_t i = 0; i < results.size(); ++i) {
        int solved = 0;
        double time = 0;
        for (const auto& r : results[i]) {
          solved += r.solved;
          time += r.planning_time_s;
        }
        std::cout << bench.planners[i] << ": solved " << solved << "/" << results[i].size() << ", mean time "
                  << time / static_cast<double>(results[i].size()) << " s\n";
      }
      std::cout << "wrote " << bench_out << " (read it with ompl_benchmark_statistics " << bench_out
                << " -d FILE.db)\n";
      return 0;
    }
    if (*experiment_cmd)
      return experimentCommand(experiment, slurm, experiment_backend, experiment_cell, experiment_status,
                               experiment_json, experiment_check, experiment_quiet, plugin_libraries,
                               registry);
    if (*report_cmd) {
      auvlab::writeReport(report);
      return 0;
    }
    if (*view_cmd) {
      if (view_json_only && view.json_out.empty())
        throw auvlab::ConfigError("view: --json-only needs --json FILE");
      view.html = !view_json_only;
      for (const auto& path : auvlab::writeEpisodeView(view)) std::cout << "wrote " << path << "\n";
      return 0;
    }
    if (*run_cmd) {
      auvlab::installStopSignalHandlers();
      run.overrides = overrides;
      run.trajectories = !no_trajectories;
      run.progress = !quiet;
      const auvlab::RunSummary s = auvlab::runJob(run, registry);
      std::cout << "episodes " << s.episodes << "  success_rate " << s.success_rate << "  collision_rate "
                << s.collision_rate << "  out_of_bounds_rate " << s.out_of_bounds_rate << "  mean_return "
                << s.mean_return << "  mean_path_length_m " << s.mean_path_length_m << "  intervention_rate "
                << s.intervention_rate << "  env_steps_per_second " << s.env_steps_per_second << "\n";
      return 0;
    }
  } catch (const auvlab::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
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
