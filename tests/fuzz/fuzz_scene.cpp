// Scene files from YAML text: the input is written as scenes/fuzz.yaml beside the shipped scenes'
// includes (common/) and meshes, so that a mutated shipped scene reaches every reader and check of
// loadScene (includes, overrides, ranges, choices, paths). The meshes it names are not built into a
// world per input (a seabed takes seconds under ASan); their bytes are the mesh harness's input.
//
// An input may hold several files, separated by lines "#--file--": the first is scenes/fuzz.yaml, the
// k-th scenes/f<k>.yaml, so that includes among them (chains, cycles, diamonds) are fuzzed too. A file
// whose text is "#fifo" or "#link:TARGET" becomes a named pipe or a symbolic link to TARGET (special
// files where a scene or include is expected).
#include <sys/stat.h>

#include <vector>

#include "auvlab/scene/scene_loader.h"
#include "fuzz_support.h"

namespace fs = std::filesystem;

namespace {
constexpr std::size_t kMaxFiles = 16;

std::vector<std::string> splitFiles(const std::string& input) {
  static const std::string sep = "#--file--\n";
  std::vector<std::string> files;
  std::size_t at = 0;
  while (files.size() + 1 < kMaxFiles) {
    const std::size_t next = input.find(sep, at);
    if (next == std::string::npos) break;
    files.push_back(input.substr(at, next - at));
    at = next + sep.size();
  }
  files.push_back(input.substr(at));
  return files;
}

/// Writes one file of the input: text, or the special file its text asks for.
void writeFile(const fs::path& path, const std::string& text) {
  std::error_code ec;
  fs::remove(path, ec);
  if (text == "#fifo") {
    ::mkfifo(path.c_str(), 0644);
  } else if (text.rfind("#link:", 0) == 0) {
    fs::create_symlink(text.substr(6, text.find('\n') - 6), path, ec);
  } else {
    auvlab::fuzz::writeInput(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path scenes = [] {
    const fs::path root = auvlab::fuzz::workDir() / "tree";
    fs::create_directories(root / "scenes");
    fs::create_symlink(fs::path(AUVLAB_SOURCE_DIR) / "scenes" / "common", root / "scenes" / "common");
    fs::create_symlink(fs::path(AUVLAB_SOURCE_DIR) / "meshes", root / "meshes");
    return root / "scenes";
  }();
  const std::vector<std::string> files = splitFiles(std::string(reinterpret_cast<const char*>(data), size));
  for (std::size_t k = 0; k < kMaxFiles; ++k) {
    const fs::path path = scenes / (k == 0 ? std::string("fuzz.yaml") : "f" + std::to_string(k) + ".yaml");
    if (k < files.size())
      writeFile(path, files[k]);
    else
      fs::remove(path);
  }
  auvlab::fuzz::expectOnlyConfigErrors([&] { auvlab::loadScene((scenes / "fuzz.yaml").string()); });
  return 0;
}
