#pragma once
// AUVLAB_VECTOR_CLONES marks a loop-heavy function to be compiled twice, for the baseline x86-64 the
// packages target (SSE2: 4 floats per instruction) and for AVX2 (8), the CPU's version picked once
// when the program loads (GCC's target_clones, an ifunc). The AVX2 clone has no FMA, so no a * b + c
// is contracted: each element rounds as in the baseline clone. Only for loops whose results do not
// depend on the vector width: elementwise ones, or reductions in source order. A reduction that
// -fassociative-math lets GCC vectorize (the DHEA kernels' files, learners/CMakeLists.txt) sums in as
// many lanes as a vector holds, so its clones would round differently: such functions are not marked.
// Elsewhere (other compilers, other architectures) the function is compiled once.
//
// Thread safety: a macro; nothing shared.

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define AUVLAB_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define AUVLAB_VECTOR_CLONES
#endif
