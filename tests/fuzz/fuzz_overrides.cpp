// `--set KEY.PATH=VALUE` values: each line of the input is one override on top of the shipped default
// scene, read as `auvlab run --set ...` reads them. The scene file and its includes are parsed once
// (SceneFile: each load parses only its overrides, on the same layers as loadScene), as the scene's
// own meshes are not rebuilt per input: what is fuzzed is the overrides and the typed readers.
#include <sstream>
#include <vector>

#include "auvlab/scene/scene_loader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auvlab::SceneFile scene(std::string(AUVLAB_SOURCE_DIR) + "/scenes/default.yaml");
  std::vector<std::string> overrides;
  std::stringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  auvlab::fuzz::expectOnlyConfigErrors([&] { scene.load(overrides); });
  return 0;
}
