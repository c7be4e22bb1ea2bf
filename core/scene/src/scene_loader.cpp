#include "auvlab/scene/scene_loader.h"

#include <filesystem>
#include <optional>
#include <sstream>

#include "auvlab/scene/scene_config.h"

namespace auvlab {

namespace {
SceneConfig readScene(ConfigNode root, const std::string& file) {
  SceneConfig scene = readConfig<SceneConfig>(std::move(root));
  scene.source_file = file;
  return scene;
}
}  // namespace

SceneConfig loadScene(const std::string& file, const std::vector<std::string>& overrides) {
  return readScene(ConfigNode::loadFile(file, overrides, "scene file"), file);
}

SceneFile::SceneFile(std::string file)
    : file_(std::move(file)),
      layers_(std::make_shared<const std::vector<SourcedNode>>(ConfigNode::fileLayers(file_, "scene file"))) {
}

SceneConfig SceneFile::load(const std::vector<std::string>& overrides) const {
  return readScene(ConfigNode::withOverrides(*layers_, overrides), file_);
}

SourceLocation locateSceneKey(const std::string& file, const std::vector<std::string>& overrides,
                              const std::string& dotted_key) {
  SourceLocation found{file, 0, 0};
  try {
    ConfigNode node = ConfigNode::loadFile(file, overrides);
    std::optional<SourcedNode> raw;  // below a list entry the walk continues in that entry's YAML
    std::stringstream keys(dotted_key);
    for (std::string key; std::getline(keys, key, '.');) {
      int index = -1;
      if (const auto bracket = key.find('['); bracket != std::string::npos) {
        index = std::stoi(key.substr(bracket + 1));
        key = key.substr(0, bracket);
      }
      std::optional<SourcedNode> hit;
      if (raw) {
        if (raw->node.IsMap() && raw->node[key]) hit = SourcedNode{raw->node[key], raw->file};
      } else if (node.has(key)) {
        hit = node.get(key);
        if (hit->node.IsMap() && index < 0) node = node.child(key);
      }
      if (!hit) break;
      if (index >= 0) {
        if (!hit->node.IsSequence() || index >= static_cast<int>(hit->node.size())) break;
        hit = SourcedNode{hit->node[static_cast<std::size_t>(index)], hit->file};
        raw = hit;
      } else if (raw) {
        raw = hit;
      }
      found = hit->location();
    }
  } catch (const std::exception&) {
    // The scene loaded before this is asked; should it not now, FILE alone is the answer.
  }
  return found;
}

std::string resolvedSceneYaml(const SceneConfig& scene) {
  return emitYaml(writeConfig(scene));
}

std::string sceneReferenceMarkdown() {
  return markdownReference<SceneConfig>();
}

}  // namespace auvlab
