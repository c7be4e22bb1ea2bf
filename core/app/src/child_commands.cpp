#include "child_commands.h"

#include <filesystem>

namespace auvlab {

std::vector<std::string> pluginArgs(const std::vector<std::string>& libraries) {
  std::vector<std::string> out;
  for (const auto& lib : libraries)
    out.insert(out.end(), {"--plugin", std::filesystem::absolute(lib).string()});
  return out;
}

std::vector<std::string> runArgs(const RunChild& c) {
  std::vector<std::string> args = pluginArgs(c.plugin_libraries);
  args.insert(args.end(), {"run", c.scene, "--seed", std::to_string(c.seed), "--episodes",
                           std::to_string(c.episodes), "--out", c.out, "--quiet"});
  if (c.first_episode > 0) args.insert(args.end(), {"--first-episode", std::to_string(c.first_episode)});
  if (!c.agent.empty()) args.insert(args.end(), {"--agent", c.agent});
  if (!c.checkpoint.empty()) args.insert(args.end(), {"--checkpoint", c.checkpoint});
  if (!c.supervisor.empty()) args.insert(args.end(), {"--supervisor", c.supervisor});
  args.insert(args.end(), c.flags.begin(), c.flags.end());
  for (const auto& ov : c.overrides) args.insert(args.end(), {"--set", ov});
  return args;
}

std::vector<std::string> trainArgs(const TrainChild& c) {
  std::vector<std::string> args = pluginArgs(c.plugin_libraries);
  args.insert(args.end(), {"train", c.scene, "--episodes", std::to_string(c.episodes), "--seed",
                           std::to_string(c.seed), "--out", c.out, "--quiet"});
  if (c.checkpoint_every > 0)
    args.insert(args.end(), {"--checkpoint-every", std::to_string(c.checkpoint_every)});
  if (!c.checkpoint_at.empty()) args.insert(args.end(), {"--checkpoint-at", c.checkpoint_at});
  if (c.resume) args.push_back("--resume");
  for (const auto& ov : c.overrides) args.insert(args.end(), {"--set", ov});
  return args;
}

}  // namespace auvlab
