#pragma once
// Loading and checking scene files. Everything a scene names (meshes) is checked here, before any
// simulation starts, so a bad file fails fast with FILE:LINE:COL.

#include <memory>
#include <string>
#include <vector>

#include "auvlab/scene/scene_types.h"

namespace auvlab {

/// Reads FILE with its includes and `--set` style overrides ("auv.mass_kg=40"). Throws ConfigError.
SceneConfig loadScene(const std::string& file, const std::vector<std::string>& overrides = {});

struct SourcedNode;

/// A scene file parsed once (with its includes), to be loaded under many sets of overrides, each load
/// parsing only its overrides: `SceneFile(f).load(o)` equals `loadScene(f, o)`. For callers that read one
/// scene again and again, such as the `--set` fuzz harness (tests/fuzz/fuzz_overrides.cpp).
/// Thread safety: the loads share the parsed YAML nodes; use one SceneFile from one thread at a time.
class SceneFile {
 public:
  /// Throws ConfigError as loadScene does for the file and its includes.
  explicit SceneFile(std::string file);
  SceneConfig load(const std::vector<std::string>& overrides = {}) const;

 private:
  std::string file_;
  std::shared_ptr<const std::vector<SourcedNode>> layers_;
};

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
