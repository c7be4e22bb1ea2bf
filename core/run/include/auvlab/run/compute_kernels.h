#pragma once
// What the process computes with, as a run records it in its metadata: the kernels of the OpenBLAS and
// oneDNN a learner plugin brought in, found without loading them (common/loaded_library.h).
//
// Thread safety: safe to call from any thread.

#include <string>

namespace auvlab {

/// The OpenBLAS kernels this process runs (openblas_get_corename(), "not loaded" before a learner
/// plugin loads OpenBLAS), and OPENBLAS_CORETYPE when set: the kernels decide the rounding, so a seeded
/// run is reproduced bit for bit only on the same ones (docs/dependencies.md).
std::string blasKernels();

/// The instruction set oneDNN's kernels use (the learners' GEMMs, learners/common/dnnl_gemm.h):
/// dnnl_get_effective_cpu_isa() of the loaded libdnnl.so.2 ("not loaded" before a learner plugin),
/// and ONEDNN_MAX_CPU_ISA when set. Like OpenBLAS's kernels, it decides the rounding.
std::string dnnlKernels();

}  // namespace auvlab
