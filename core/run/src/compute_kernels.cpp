#include "auvlab/run/compute_kernels.h"

#include <cstdlib>
#include <utility>

#include "auvlab/common/loaded_library.h"

namespace auvlab {

std::string blasKernels() {
  std::string core = "not loaded";
  using CoreName = char* (*)();
  if (auto name =
          reinterpret_cast<CoreName>(loadedLibrarySymbol("libopenblas.so.0", "openblas_get_corename")))
    core = name();
  if (const char* forced = std::getenv("OPENBLAS_CORETYPE"))
    core += std::string(" (OPENBLAS_CORETYPE=") + forced + ")";
  return core;
}

std::string dnnlKernels() {
  std::string isa = "not loaded";
  using EffectiveIsa = int (*)();  // dnnl_cpu_isa_t, values from oneDNN 2.6's dnnl_types.h
  if (auto get =
          reinterpret_cast<EffectiveIsa>(loadedLibrarySymbol("libdnnl.so.2", "dnnl_get_effective_cpu_isa"))) {
    const int value = get();
    const std::pair<int, const char*> names[] = {{0x1, "sse41"},
                                                 {0x3, "avx"},
                                                 {0x7, "avx2"},
                                                 {0x407, "avx2_vnni"},
                                                 {0x27, "avx512_core"},
                                                 {0x67, "avx512_core_vnni"},
                                                 {0xe7, "avx512_core_bf16"},
                                                 {0x3e7, "avx512_core_amx"}};
    isa = "isa " + std::to_string(value);
    for (const auto& [v, name] : names)
      if (v == value) isa = name;
  }
  if (const char* forced = std::getenv("ONEDNN_MAX_CPU_ISA"))
    isa += std::string(" (ONEDNN_MAX_CPU_ISA=") + forced + ")";
  return isa;
}

}  // namespace auvlab
