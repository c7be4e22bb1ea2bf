#pragma once
// Loading and checking scene files. Everything a scene names (meshes) is checked here, before any
// simulation starts, so a bad file fails fast with FILE:LINE:COL.

#include <string>
#include <vector>

#include "auvlab/scene/scene_types.h"

namespace auvlab {

/// Reads FILE with its includes and `--set` style overrides ("auv.mass_kg=40"). Throws ConfigError.
SceneConfig loadScene(const std::string& file, const std::vector<std::string>& overrides = {});

/// Where the scene (FILE with its includes and overrides) sets a dotted key ("current.mean_flow_mps",
/// "obstacles[2].motion"): the entry itself, else the nearest enclosing one the scene writes, else FILE.
SourceLocation locateSceneKey(const std::string& file, const std::vector<std::string>& overrides,
                              const std::string& dotted_key);

/// The resolved scene as YAML text (every default filled in, paths absolute).
std::string resolvedSceneYaml(const SceneConfig& scene);

/// The scene file reference: a Markdown table of every key with its type, default, range and meaning,
/// generated from the schema (`auvlab schema`, docs/scene-reference.md).
std::string sceneReferenceMarkdown();

}  // namespace auvlab
