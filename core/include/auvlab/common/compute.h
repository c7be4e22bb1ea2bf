#pragma once
// Process-wide compute settings that have to be made before a plugin loads a numerical library.
//
// Thread safety: call chooseBlasKernels() once, at the start of main, before threads exist.

#include <string>

namespace auvlab {

/// Debian 12's OpenBLAS 0.3.21 does not know AMD Zen 4 and Zen 5 and falls back to its Haswell (AVX2)
/// kernels; on those CPUs its SkylakeX (AVX-512) kernels, with their small-matrix paths, make a
/// DHEA-MECD update about 20% faster (docs/dependencies.md). Sets OPENBLAS_CORETYPE=SkylakeX on AMD
/// CPUs with AVX-512 unless OPENBLAS_CORETYPE is already set. OpenBLAS reads it once, when it loads:
/// `auvlab` loads it with the learner plugins, after main starts; scripts/common.sh makes the same
/// choice for the test and benchmark programs that link it directly.
void chooseBlasKernels();

/// OPENBLAS_CORETYPE as this process sees it ("auto" when unset), for run records: the kernels decide
/// the rounding, so a seeded run is reproduced bit for bit only with the same ones.
std::string blasKernels();

}  // namespace auvlab
