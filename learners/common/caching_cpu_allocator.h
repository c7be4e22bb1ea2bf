#pragma once
// LibTorch's CPU allocations from a cache of freed blocks: an update at batch 64 allocates about two
// hundred tensors (the written-out kernels' intermediates among them) and frees them again; through
// glibc that was 7-8% of an update in `perf` (malloc, free, consolidation, and page faults for the
// blocks above its mmap threshold). Freed blocks are kept per power-of-two size class and handed out
// again, as LibTorch's CUDA caching allocator does on the GPU; the cache grows to the peak working set
// (at most twice it, by the rounding) and is never returned to the system. Values are unaffected (new
// tensors' contents are unspecified either way), so runs stay deterministic.
//
// Thread safety: installing and every allocation and release are thread-safe.

namespace auvlab::learning {

/// Makes the caching allocator LibTorch's CPU allocator for the rest of the process (idempotent). The
/// library that holds it is pinned in memory, since tensors it hands out may be freed at exit.
void useCachingCpuAllocator();

}  // namespace auvlab::learning
