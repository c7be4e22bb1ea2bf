#pragma once
// The command lines of the `auvlab run` and `auvlab train` children that the application's drivers
// start: an experiment's training and evaluation stages, a regression suite's cases and replays, and the
// rate probes. One builder per command, so each option is spelled and ordered in one place. Internal to
// the core.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace auvlab {

/// `--plugin ABSOLUTE_PATH` for each library, in order.
std::vector<std::string> pluginArgs(const std::vector<std::string>& libraries);

/// What every child is given: the plugins, the scene, the seed, the episodes and the output directory.
struct ChildTarget {
  ChildTarget(std::vector<std::string> plugin_libraries_, std::string scene_, std::uint64_t seed_,
              int episodes_, std::string out_)
      : plugin_libraries(std::move(plugin_libraries_)),
        scene(std::move(scene_)),
        seed(seed_),
        episodes(episodes_),
        out(std::move(out_)) {}

  std::vector<std::string> plugin_libraries;
  std::string scene;
  std::uint64_t seed = 0;
  int episodes = 0;
  std::string out;
};

/// What an `auvlab run` child is given. Empty strings and zero counts are left out.
struct RunChild : ChildTarget {
  using ChildTarget::ChildTarget;
  int first_episode = 0;               // --first-episode when > 0
  std::string agent;                   // --agent ALIAS (a checkpoint names its own)
  std::string checkpoint;              // --checkpoint DIR
  std::string supervisor;              // --supervisor ALIAS
  std::vector<std::string> flags;      // options without a value (--resume, --overwrite, ...)
  std::vector<std::string> overrides;  // --set KEY=VALUE each, last
};

/// The arguments of `child` without the executable: the plugins, `run SCENE --seed S --episodes N --out
/// DIR --quiet`, then the optional parts in the order of the struct.
std::vector<std::string> runArgs(const RunChild& child);

/// What an `auvlab train` child is given. Empty strings and zero counts are left out.
struct TrainChild : ChildTarget {
  using ChildTarget::ChildTarget;
  int checkpoint_every = 0;            // --checkpoint-every N when > 0
  std::string checkpoint_at;           // --checkpoint-at B1,B2,...
  bool resume = false;                 // --resume
  std::vector<std::string> overrides;  // --set KEY=VALUE each, last
};

/// The arguments of `child` without the executable: the plugins, `train SCENE --episodes N --seed S
/// --out DIR --quiet`, then the optional parts in the order of the struct.
std::vector<std::string> trainArgs(const TrainChild& child);

}  // namespace auvlab
