#pragma once
// Where two resolved scenes (the `scene:` of run directories' config.yaml) differ: for a regression
// check (a scene file edited since the record) and a grid (a scene file edited under its finished cells).
//
// Thread safety: free functions over their arguments.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "auvlab/common/error.h"

namespace auvlab {

/// Whether keys written on one side only count as differences: a record made by this build (MustMatch),
/// or cells run by a build of another version, whose resolved scene may hold more or fewer keys, each at
/// its default (CommonOnly).
enum class SceneKeys { MustMatch, CommonOnly };

inline std::string yamlText(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

/// The first key path where two resolved scenes differ, as "KEY WAS -> NOW" ("" when none). A file entry
/// (a resolved scene names its files by absolute path) compares by file name, so that a record made in
/// another checkout matches.
inline std::string sceneDifference(const YAML::Node& was, const YAML::Node& now, const std::string& at,
                                   SceneKeys keys) {
  namespace fs = std::filesystem;
  const auto change = [&] { return at + " " + yamlText(was) + " -> " + yamlText(now); };
  if (was.Type() != now.Type()) return change();
  if (was.IsScalar()) {
    const std::string &a = was.Scalar(), &b = now.Scalar();
    const bool files = a.rfind('/', 0) == 0 && b.rfind('/', 0) == 0;
    return (files ? fs::path(a).filename() == fs::path(b).filename() : a == b) ? "" : change();
  }
  if (was.IsSequence()) {
    if (was.size() != now.size()) return change();
    for (std::size_t i = 0; i < was.size(); ++i)
      if (auto d = sceneDifference(was[i], now[i], at + "[" + std::to_string(i) + "]", keys); !d.empty())
        return d;
    return "";
  }
  if (!was.IsMap()) return "";
  const bool must_match = keys == SceneKeys::MustMatch;
  for (const auto& kv : was) {
    const std::string key = kv.first.Scalar();
    if (!now[key]) {
      if (must_match) return at + "." + key + " removed";
      continue;
    }
    if (auto d = sceneDifference(kv.second, now[key], at + "." + key, keys); !d.empty()) return d;
  }
  if (must_match)
    for (const auto& kv : now)
      if (!was[kv.first.Scalar()]) return at + "." + kv.first.Scalar() + " added";
  return "";
}

/// The scene of a resolved configuration without what is not its world (its name and description) and
/// what a run sets of its own (the agent; the supervisor's switch and planner, which `--supervisor` sets:
/// its margins and budgets are the scene's): what two runs of one world share.
inline YAML::Node sceneWorld(YAML::Node scene) {
  for (const char* key : {"name", "description", "agent"}) scene.remove(key);
  if (scene["supervisor"] && scene["supervisor"].IsMap())
    for (const char* own : {"enabled", "planner"}) scene["supervisor"].remove(own);
  return scene;
}

/// Where the world of `now` (a resolved scene, sceneWorld) differs from what the run directory's
/// config.yaml at `ran` holds, on the keys both hold (SceneKeys::CommonOnly: a build of another version
/// may write more or fewer); "" when they agree. ConfigError naming `ran` when it cannot be read.
inline std::string worldDifference(const std::filesystem::path& ran, const YAML::Node& now) {
  YAML::Node was;
  try {
    was = YAML::LoadFile(ran.string())["scene"];
  } catch (const YAML::Exception& e) {
    throw ConfigError(SourceLocation{ran.string(), 0, 0}, std::string("cannot be read: ") + e.what());
  }
  return sceneDifference(sceneWorld(was), sceneWorld(YAML::Clone(now)), "scene", SceneKeys::CommonOnly);
}

}  // namespace auvlab
