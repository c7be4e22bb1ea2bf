#include "auvlab/common/loaded_library.h"

#include <dlfcn.h>

namespace auvlab {

void* loadedLibrarySymbol(const char* library, const char* name) {
  // RTLD_NOLOAD: only a handle to a library already in the process (a learner plugin's torch).
  void* handle = dlopen(library, RTLD_LAZY | RTLD_NOLOAD);
  if (!handle) return nullptr;
  void* symbol = dlsym(handle, name);
  dlclose(handle);  // drops only our reference; torch's keeps the library (and the symbol) in place
  return symbol;
}

}  // namespace auvlab
