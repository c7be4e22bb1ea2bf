#include "auvlab/scene/scene_loader.h"

#include <filesystem>

namespace auvlab {

SceneConfig loadScene(const std::string& file, const std::vector<std::string>& overrides) {
  if (!std::filesystem::exists(file)) throw ConfigError(SourceLocation{file, 0, 0}, "scene file not found");
  ConfigNode root = ConfigNode::loadFile(file, overrides);
  SceneConfig scene = readConfig<SceneConfig>(std::move(root));
  scene.source_file = file;
  return scene;
}

std::string resolvedSceneYaml(const SceneConfig& scene) {
  return emitYaml(writeConfig(scene));
}

}  // namespace auvlab
