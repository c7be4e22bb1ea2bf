#pragma once
// Where this auvlab's plugins and data are, found from the core library's own location (dladdr), so
// that a build tree and an installed tree work alike and no path of the source or build folder is
// compiled into the binaries (the install test checks that none is):
//   installed:  PREFIX/lib/libauvlab_core.so, PREFIX/lib/auvlab/plugins/, PREFIX/share/auvlab/
//   build tree: BUILD/lib/libauvlab_core.so,  BUILD/plugins/,             BUILD/share/auvlab/
//
// Thread safety: pure functions of the process's loaded image; any thread.

#include <string>
#include <vector>

namespace auvlab {

/// The folder holding libauvlab_core.so.
std::string coreLibraryDir();

/// The folders searched for plugins after AUVLAB_PLUGIN_PATH (those that exist).
std::vector<std::string> defaultPluginDirs();

/// PREFIX/share/auvlab (or BUILD/share/auvlab): the report script, scenes, meshes, experiments.
std::string dataDir();

}  // namespace auvlab
