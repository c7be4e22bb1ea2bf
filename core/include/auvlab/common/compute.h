#pragma once
// What the process computes with: the OpenBLAS a learner plugin brought in, found without loading it.
//
// Thread safety: safe to call from any thread.

#include <string>

namespace auvlab {

/// The address of `name` in the process's OpenBLAS (libopenblas.so.0), or nullptr when OpenBLAS is not
/// loaded or has no such symbol. Never loads OpenBLAS. The address stays valid while torch keeps the
/// library loaded, i.e. for the life of a process that loaded a learner plugin.
void* loadedOpenBlasSymbol(const char* name);

/// The OpenBLAS kernels this process runs (openblas_get_corename(), "not loaded" before a learner
/// plugin loads OpenBLAS), and OPENBLAS_CORETYPE when set: the kernels decide the rounding, so a seeded
/// run is reproduced bit for bit only on the same ones (docs/dependencies.md).
std::string blasKernels();

}  // namespace auvlab
