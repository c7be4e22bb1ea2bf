// Checkpoints: the input is the manifest.json of a checkpoint folder that holds one learner file, then
// the folder is resolved and verified as `--checkpoint` and `train --resume` do before any learner state
// changes (the learner's own bytes are LibTorch's archive format, checked against the manifest's
// checksums before LibTorch reads them).
#include "auvlab/run/checkpoint.h"
#include "fuzz_support.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = auvlab::fuzz::workDir() / "checkpoints" / "ckpt-000004";
    fs::create_directories(d / "learner");
    std::ofstream(d / "learner" / "state.pt") << "learner bytes";
    return d;
  }();
  auvlab::fuzz::writeInput(dir / "manifest.json", data, size);
  auvlab::fuzz::expectOnlyConfigErrors(
      [&] { auvlab::verifyCheckpoint(auvlab::resolveCheckpoint(dir.string())); });
  return 0;
}
