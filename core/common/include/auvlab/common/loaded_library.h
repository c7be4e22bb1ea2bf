#pragma once
// Symbols of shared libraries the process has already loaded (a plugin's dependencies), found without
// loading anything.
//
// Thread safety: safe to call from any thread.

namespace auvlab {

/// The address of `name` in `library` (as dlopen names it, "libopenblas.so.0") when the process has
/// already loaded that library, else nullptr; never loads it. The address stays valid while whoever
/// loaded the library keeps it loaded (a learner plugin's torch: the life of the process).
void* loadedLibrarySymbol(const char* library, const char* name);

}  // namespace auvlab
