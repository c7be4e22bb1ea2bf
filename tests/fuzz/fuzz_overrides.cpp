// `--set KEY.PATH=VALUE` values: each line of the input is one override on top of the shipped default
// scene, read as `auvlab run --set ...` reads them (the scene's own meshes are not rebuilt per input).
#include <sstream>
#include <vector>

#include "auvlab/scene/scene_loader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> overrides;
  std::stringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  auvlab::fuzz::expectOnlyConfigErrors(
      [&] { auvlab::loadScene(std::string(AUVLAB_SOURCE_DIR) + "/scenes/default.yaml", overrides); });
  return 0;
}
