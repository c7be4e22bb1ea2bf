// Scene files from YAML text: the input is written as scenes/fuzz.yaml beside the shipped scenes'
// includes (common/) and meshes, so that a mutated shipped scene reaches every reader and check of
// loadScene (includes, overrides, ranges, choices, paths). The meshes it names are not built into a
// world per input (a seabed takes seconds under ASan); their bytes are the mesh harness's input.
#include "auvlab/scene/scene_loader.h"
#include "fuzz_support.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path scenes = [] {
    const fs::path root = auvlab::fuzz::workDir() / "tree";
    fs::create_directories(root / "scenes");
    fs::create_symlink(fs::path(AUVLAB_SOURCE_DIR) / "scenes" / "common", root / "scenes" / "common");
    fs::create_symlink(fs::path(AUVLAB_SOURCE_DIR) / "meshes", root / "meshes");
    return root / "scenes";
  }();
  const std::string file = auvlab::fuzz::writeInput(scenes / "fuzz.yaml", data, size);
  auvlab::fuzz::expectOnlyConfigErrors([&] { auvlab::loadScene(file); });
  return 0;
}
