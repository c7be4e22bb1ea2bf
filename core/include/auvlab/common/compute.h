#pragma once
// What the process computes with: the OpenBLAS and oneDNN a learner plugin brought in, found without
// loading them.
//
// Thread safety: safe to call from any thread.

#include <string>

namespace auvlab {

/// The address of `name` in the process's OpenBLAS (libopenblas.so.0), or nullptr when OpenBLAS is not
/// loaded or has no such symbol. Never loads OpenBLAS. The address stays valid while torch keeps the
/// library loaded, i.e. for the life of a process that loaded a learner plugin.
void* loadedOpenBlasSymbol(const char* name);

/// The same for any shared library already in the process (`library` as dlopen names it).
void* loadedLibrarySymbol(const char* library, const char* name);

/// The OpenBLAS kernels this process runs (openblas_get_corename(), "not loaded" before a learner
/// plugin loads OpenBLAS), and OPENBLAS_CORETYPE when set: the kernels decide the rounding, so a seeded
/// run is reproduced bit for bit only on the same ones (docs/dependencies.md).
std::string blasKernels();

/// The instruction set oneDNN's kernels use (the learners' GEMMs, learners/common/dnnl_gemm.h):
/// dnnl_get_effective_cpu_isa() of the loaded libdnnl.so.2 ("not loaded" before a learner plugin),
/// and ONEDNN_MAX_CPU_ISA when set. Like OpenBLAS's kernels, it decides the rounding.
std::string dnnlKernels();

}  // namespace auvlab
