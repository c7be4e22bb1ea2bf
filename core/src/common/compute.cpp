#include "auvlab/common/compute.h"

#include <cstdlib>

namespace auvlab {

void chooseBlasKernels() {
  if (std::getenv("OPENBLAS_CORETYPE")) return;  // the user's choice
#if defined(__x86_64__)
  __builtin_cpu_init();
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
                      __builtin_cpu_supports("avx512cd");
  // Intel CPUs with AVX-512 are recognized by OpenBLAS 0.3.21 itself.
  if (avx512 && __builtin_cpu_is("amd")) setenv("OPENBLAS_CORETYPE", "SkylakeX", 0);
#endif
}

std::string blasKernels() {
  const char* core = std::getenv("OPENBLAS_CORETYPE");
  return core ? core : "auto";
}

}  // namespace auvlab
