// The `auvlab` command line. CLI11 is included only here (it costs seconds per file that includes it).
// Exit codes: 0 success, 2 bad input (file:line:col named), 1 internal error.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "auvlab/common/error.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"

namespace {

int validate(const std::vector<std::string>& files, const std::vector<std::string>& overrides) {
  int bad = 0;
  for (const auto& f : files) {
    try {
      const auvlab::SceneConfig scene = auvlab::loadScene(f, overrides);
      std::cout << f << ": ok (" << scene.name << ", " << scene.obstacles.size() << " obstacles, "
                << scene.targets.count << " targets, " << scene.observation.preset << " features)\n";
    } catch (const auvlab::ConfigError& e) {
      std::cerr << e.what() << "\n";
      ++bad;
    }
  }
  return bad ? auvlab::kExitBadInput : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvlab: collision-aware planning and learning for AUVs"};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();

  std::vector<std::string> overrides;

  auto* validate_cmd = app.add_subcommand("validate", "check scene files without running anything");
  std::vector<std::string> validate_files;
  validate_cmd->add_option("scenes", validate_files, "scene files")->required();
  validate_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");

  auto* run_cmd = app.add_subcommand("run", "run episodes of an agent and write a run directory");
  auvlab::RunOptions run;
  run_cmd->add_option("scene", run.scene_file, "scene file")->required();
  run_cmd->add_option("--agent", run.agent, "agent name (greedy, random, or a plugin alias)")
      ->capture_default_str();
  run_cmd->add_option("--episodes", run.episodes, "number of episodes")->capture_default_str();
  run_cmd->add_option("--seed", run.seed, "run seed")->capture_default_str();
  run_cmd->add_option("--out", run.out_dir, "run directory")->required();
  run_cmd->add_option("--set", overrides, "override KEY.PATH=VALUE (repeatable)");
  run_cmd->add_flag("--resume", run.resume, "continue a run directory that holds fewer episodes");
  run_cmd->add_flag("--overwrite", run.overwrite, "replace the results in the run directory");
  bool no_trajectories = false;
  run_cmd->add_flag("--no-trajectories", no_trajectories, "do not write per-step trajectories");
  bool quiet = false;
  run_cmd->add_flag("--quiet", quiet, "no progress lines");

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
    if (*validate_cmd) return validate(validate_files, overrides);
    if (*schema_cmd) {
      std::cout << auvlab::markdownReference<auvlab::SceneConfig>();
      return 0;
    }
    if (*run_cmd) {
      run.overrides = overrides;
      run.trajectories = !no_trajectories;
      run.progress = !quiet;
      const auvlab::RunSummary s = auvlab::runJob(run);
      std::cout << "episodes " << s.episodes << "  success_rate " << s.success_rate << "  collision_rate "
                << s.collision_rate << "  out_of_bounds_rate " << s.out_of_bounds_rate << "  mean_return "
                << s.mean_return << "  mean_path_length_m " << s.mean_path_length_m
                << "  env_steps_per_second " << s.env_steps_per_second << "\n";
      return 0;
    }
  } catch (const auvlab::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return auvlab::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
