// Experiment files: the input is written as experiments/fuzz.yaml beside the shipped scenes, and read
// and checked as `auvlab experiment FILE --check` does (every scene with its overrides, every agent).
#include "auvlab/app/experiment.h"
#include "auvlab/plugin_api/registry.h"
#include "fuzz_support.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path experiments = [] {
    const fs::path root = auvlab::fuzz::workDir() / "tree";
    fs::create_directories(root / "experiments");
    fs::create_symlink(fs::path(AUVLAB_SOURCE_DIR) / "scenes", root / "scenes");
    fs::create_symlink(fs::path(AUVLAB_SOURCE_DIR) / "meshes", root / "meshes");
    return root / "experiments";
  }();
  static const auvlab::PluginRegistry registry;
  const std::string file = auvlab::fuzz::writeInput(experiments / "fuzz.yaml", data, size);
  auvlab::fuzz::expectOnlyConfigErrors([&] {
    const auto config = auvlab::loadExperiment(file, registry);
    auvlab::experimentCells(config, registry, (auvlab::fuzz::workDir() / "out").string());
  });
  return 0;
}
