#include "auvlab/common/compute.h"

#include <dlfcn.h>

#include <cstdlib>

namespace auvlab {

std::string blasKernels() {
  std::string core = "not loaded";
  // RTLD_NOLOAD: only asks about an OpenBLAS already in the process (a learner plugin's), never loads it.
  if (void* blas = dlopen("libopenblas.so.0", RTLD_NOW | RTLD_NOLOAD)) {
    using CoreName = char* (*)();
    if (auto name = reinterpret_cast<CoreName>(dlsym(blas, "openblas_get_corename"))) core = name();
    dlclose(blas);
  }
  if (const char* forced = std::getenv("OPENBLAS_CORETYPE"))
    core += std::string(" (OPENBLAS_CORETYPE=") + forced + ")";
  return core;
}

}  // namespace auvlab
