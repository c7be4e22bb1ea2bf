#include "auvlab/common/compute.h"

#include <dlfcn.h>

#include <cstdlib>

namespace auvlab {

void* loadedOpenBlasSymbol(const char* name) {
  // RTLD_NOLOAD: only a handle to an OpenBLAS already in the process (a learner plugin's torch).
  void* blas = dlopen("libopenblas.so.0", RTLD_LAZY | RTLD_NOLOAD);
  if (!blas) return nullptr;
  void* symbol = dlsym(blas, name);
  dlclose(blas);  // drops only our reference; torch's keeps the library (and the symbol) in place
  return symbol;
}

std::string blasKernels() {
  std::string core = "not loaded";
  using CoreName = char* (*)();
  if (auto name = reinterpret_cast<CoreName>(loadedOpenBlasSymbol("openblas_get_corename"))) core = name();
  if (const char* forced = std::getenv("OPENBLAS_CORETYPE"))
    core += std::string(" (OPENBLAS_CORETYPE=") + forced + ")";
  return core;
}

}  // namespace auvlab
