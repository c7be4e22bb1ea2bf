#include "auvlab/common/install_layout.h"

#include <dlfcn.h>

#include <filesystem>

#ifndef AUVLAB_LIB_TO_DATA
#define AUVLAB_LIB_TO_DATA "../share/auvlab"
#endif

namespace auvlab {
namespace fs = std::filesystem;

std::string coreLibraryDir() {
  Dl_info info = {};
  if (dladdr(reinterpret_cast<void*>(&coreLibraryDir), &info) == 0 || !info.dli_fname) return ".";
  return fs::weakly_canonical(fs::path(info.dli_fname)).parent_path().string();
}

std::vector<std::string> defaultPluginDirs() {
  const fs::path lib(coreLibraryDir());
  std::vector<std::string> out;
  for (const fs::path& dir : {lib / "auvlab" / "plugins", lib.parent_path() / "plugins"})
    if (fs::is_directory(dir)) out.push_back(dir.string());
  return out;
}

std::string dataDir() {
  // BUILD/lib/../share/auvlab in a build tree; the installed layout's own relative path otherwise
  // (PREFIX/lib/x86_64-linux-gnu/../../share/auvlab with a multiarch libdir).
  const fs::path lib(coreLibraryDir());
  const fs::path installed = (lib / AUVLAB_LIB_TO_DATA).lexically_normal();
  const fs::path build = lib.parent_path() / "share" / "auvlab";
  return (fs::is_directory(installed) ? installed : build).string();
}

}  // namespace auvlab
