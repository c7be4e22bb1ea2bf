#pragma once
// Dense layers and batched matrix products whose GEMMs run in oneDNN (dnnl_sgemm) instead of the BLAS
// that LibTorch links (OpenBLAS on Debian), as autograd functions with their backward written out.
//
// Why: the small products of a batch-64 update (64 x 64 x 64 up to 1600 x 64 x 64) ran at 66-92
// GFLOP/s in OpenBLAS with the Haswell kernels that this machine's environment selects
// (OPENBLAS_CORETYPE=Haswell) and at 95-154 with its AVX-512 kernels; oneDNN's JIT sgemm ran the same
// shapes at 136-198 GFLOP/s (measured, docs/dhea-mecd.md). oneDNN chooses its kernels from the CPU
// itself (ONEDNN_MAX_CPU_ISA caps them), and LibTorch already loads it: Debian builds LibTorch against
// the system libdnnl.so.2. LibTorch 1.13 sends fp32 matmul to BLAS only; its oneDNN path is for bf16.
// batchedMatmul also replaces at::bmm, which in this version loops over the batch with three select()s
// and an addmm per matrix.
//
// The results equal torch::linear / torch::matmul up to float rounding (the summation order of the
// GEMM differs); tests compare values and gradients with LibTorch's own ops. Fixed thread count and
// CPU: deterministic. oneDNN runs on the calling thread's OpenMP thread count, which LibTorch sets
// (at::set_num_threads, also on its inter-op threads).
//
// Inputs must be float32 CPU tensors; any strides (operands are made contiguous where the GEMM needs
// it). Thread safety: the functions are reentrant; autograd nodes follow LibTorch's rules.

#include <torch/torch.h>

#include <cstdint>

namespace auvlab::learning {

/// Floating-point operations (2 M N K per product) of every GEMM these functions ran in this process,
/// forward and backward: what bench_learner divides by an update's time to say how close the update
/// runs to the machine's GEMM throughput. A relaxed atomic counter (safe from any thread).
std::uint64_t gemmFlops();

/// Row-major C[M, N] = op(A)[M, K] op(B)[K, N] + beta C (dnnl_sgemm's convention, alpha 1), counted in
/// gemmFlops(). For kernels that hold their operands as raw buffers (the fused DHEA encoder).
void sgemm(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, const float* A, int64_t lda,
           const float* B, int64_t ldb, float beta, float* C, int64_t ldc);

/// Every row of y [rows, n] set to `row` (n floats): a dense layer's bias before its GEMM adds X W^T.
void fillRows(float* y, int64_t rows, int64_t n, const float* row);

/// Adds the sums of the first n columns of x [rows, ld] (ld = n when 0) to out: a bias's gradient.
void addColumnSums(const float* x, int64_t rows, int64_t n, float* out, int64_t ld = 0);

/// y = x W^T + b, as torch::linear: x [..., in], weight [out, in], bias [out] or undefined.
torch::Tensor linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias = {});

/// The same with the output transposed: Y^T [out, rows], rows = the product of x's leading sizes.
torch::Tensor linearToColumns(const torch::Tensor& x, const torch::Tensor& weight,
                              const torch::Tensor& bias = {});
/// The same with the input transposed: x_t [in, ...] (rows = the product of the other sizes) -> [rows, out].
torch::Tensor linearFromColumns(const torch::Tensor& x_t, const torch::Tensor& weight,
                                const torch::Tensor& bias = {});

/// linear with a torch::nn::Linear's parameters.
inline torch::Tensor applyLinear(const torch::nn::LinearImpl& layer, const torch::Tensor& x) {
  return linear(x, layer.weight, layer.bias);
}

/// C_n = A_n B_n + bias_n for n < N: a [N, M, K], or [M, K] shared by every n; b [N, K, P]; bias [N, P]
/// (added to every row) or undefined. Returns [N, M, P]. Views with a unit last stride (e.g. a narrow()
/// of a parameter) are read in place.
torch::Tensor batchedMatmul(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& bias = {});

}  // namespace auvlab::learning
