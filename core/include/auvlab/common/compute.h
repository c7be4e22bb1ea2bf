#pragma once
// What the process computes with, for run records.
//
// Thread safety: safe to call from any thread.

#include <string>

namespace auvlab {

/// The OpenBLAS kernels this process runs (openblas_get_corename(), "not loaded" before a learner
/// plugin loads OpenBLAS), and OPENBLAS_CORETYPE when set: the kernels decide the rounding, so a seeded
/// run is reproduced bit for bit only on the same ones (docs/dependencies.md). This machine's
/// environment sets OPENBLAS_CORETYPE=Haswell; OpenBLAS's own choice here would be Cooperlake.
std::string blasKernels();

}  // namespace auvlab
