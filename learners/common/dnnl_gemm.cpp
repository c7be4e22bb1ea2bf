#include "dnnl_gemm.h"
#include "vector_clones.h"

#include <oneapi/dnnl/dnnl.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>

namespace auvlab::learning {
namespace {
std::atomic<std::uint64_t> g_gemm_flops{0};
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

}  // namespace

void sgemm(bool trans_a, bool trans_b, int64_t M, int64_t N, int64_t K, const float* A, int64_t lda,
           const float* B, int64_t ldb, float beta, float* C, int64_t ldc) {
  if (M == 0 || N == 0) return;
  if (K == 0) {  // nothing to multiply: C = beta C
    for (int64_t i = 0; i < M; ++i)
      for (int64_t j = 0; j < N; ++j) C[i * ldc + j] = beta == 0.0f ? 0.0f : beta * C[i * ldc + j];
    return;
  }
  g_gemm_flops.fetch_add(static_cast<std::uint64_t>(2 * M * N * K), std::memory_order_relaxed);
  const dnnl_status_t status =
      dnnl_sgemm(trans_a ? 'T' : 'N', trans_b ? 'T' : 'N', M, N, K, 1.0f, A, lda, B, ldb, beta, C, ldc);
  if (status != dnnl_success)
    throw std::runtime_error("dnnl_sgemm failed (status " + std::to_string(static_cast<int>(status)) + ")");
}

AUVLAB_VECTOR_CLONES void fillRows(float* __restrict y, int64_t rows, int64_t n,
                                   const float* __restrict row) {
  // A copy loop rather than a memcpy per row: the rows are short (a bias of 8-192 floats), and the
  // calls cost more than the copying (1.3% of a DHEA-MECD update in perf).
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t j = 0; j < n; ++j) y[r * n + j] = row[j];
}

AUVLAB_VECTOR_CLONES void addColumnSums(const float* x, int64_t rows, int64_t n, float* out, int64_t ld) {
  if (ld == 0) ld = n;
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t j = 0; j < n; ++j) out[j] += x[r * ld + j];
}

std::uint64_t gemmFlops() {
  return g_gemm_flops.load(std::memory_order_relaxed);
}

namespace {

void checkFloat(const torch::Tensor& t, const char* what) {
  TORCH_CHECK(t.scalar_type() == torch::kFloat32 && t.device().is_cpu(), "auvlab::learning::", what,
              ": float32 CPU tensors only, got ", t.toString());
}

// ---- linear ----
// Y = X W^T + b with X [rows, in] and Y [rows, out], either of them optionally held transposed
// ("columns": X^T [in, rows], Y^T [out, rows]). Reading or writing the transpose lets a caller skip a
// permuted copy (the attention's [tokens, batch, n] <-> per-head layouts); the GEMMs read either.

struct LinearLayout {
  bool in_columns = false, out_columns = false;
};

/// x as the GEMM reads it: [rows, in], or [in, rows] for columns (contiguous either way).
torch::Tensor matrixOf(const torch::Tensor& x, int64_t in, bool columns) {
  return (columns ? x.reshape({in, -1}) : x.reshape({-1, in})).contiguous();
}

void linearForward(const torch::Tensor& x2, const torch::Tensor& weight, const torch::Tensor& bias,
                   LinearLayout l, torch::Tensor& y) {
  const int64_t in = weight.size(1), out = weight.size(0), rows = x2.numel() / in;
  const float *X = x2.data_ptr<float>(), *W = weight.data_ptr<float>();
  float* Y = y.data_ptr<float>();
  float beta = 0.0f;
  if (bias.defined()) {
    const torch::Tensor b = bias.contiguous();
    const float* b_ptr = b.data_ptr<float>();
    if (l.out_columns)
      for (int64_t o = 0; o < out; ++o) std::fill(Y + o * rows, Y + (o + 1) * rows, b_ptr[o]);
    else
      fillRows(Y, rows, out, b_ptr);
    beta = 1.0f;
  }
  if (l.out_columns)  // Y^T [out, rows] = W X^T
    sgemm(false, !l.in_columns, out, rows, in, W, in, X, l.in_columns ? rows : in, beta, Y, rows);
  else  // Y [rows, out] = X W^T
    sgemm(l.in_columns, true, rows, out, in, X, l.in_columns ? rows : in, W, in, beta, Y, out);
}

struct LinearFunction : torch::autograd::Function<LinearFunction> {
  // The bias is optional: LibTorch registers an empty optional as no input (an undefined tensor fails).
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const c10::optional<torch::Tensor>& bias, std::vector<int64_t> out_shape,
                               LinearLayout layout) {
    const torch::Tensor x2 = matrixOf(x, weight.size(1), layout.in_columns);
    ctx->save_for_backward({x2, weight});
    ctx->saved_data["bias"] = bias.has_value();
    ctx->saved_data["in_columns"] = layout.in_columns;
    ctx->saved_data["out_columns"] = layout.out_columns;
    ctx->saved_data["x_shape"] = x.sizes().vec();
    torch::Tensor y = torch::empty(out_shape, x.options());
    linearForward(x2, weight, bias.value_or(torch::Tensor()), layout, y);
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x2 = saved[0], &weight = saved[1];
    const bool in_c = ctx->saved_data["in_columns"].toBool(), out_c = ctx->saved_data["out_columns"].toBool();
    const int64_t in = weight.size(1), out = weight.size(0), rows = x2.numel() / in;
    const torch::Tensor g = grads[0].contiguous();  // dL/dY, [rows, out] or [out, rows]
    const float *G = g.data_ptr<float>(), *W = weight.data_ptr<float>(), *X = x2.data_ptr<float>();
    const int64_t ldg = out_c ? rows : out, ldx = in_c ? rows : in;
    torch::Tensor d_x, d_w, d_b;
    if (ctx->needs_input_grad(0)) {  // dL/dX = G W, or its transpose W^T G^T
      d_x = torch::empty(ctx->saved_data["x_shape"].toIntVector(), g.options());
      if (in_c)
        sgemm(true, !out_c, in, rows, out, W, in, G, ldg, 0.0f, d_x.data_ptr<float>(), rows);
      else
        sgemm(out_c, false, rows, in, out, G, ldg, W, in, 0.0f, d_x.data_ptr<float>(), in);
    }
    if (ctx->needs_input_grad(1)) {  // dL/dW = G^T X
      d_w = torch::empty({out, in}, g.options());
      sgemm(!out_c, in_c, out, in, rows, G, ldg, X, ldx, 0.0f, d_w.data_ptr<float>(), in);
    }
    if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(2))
      d_b = g.view({-1, out_c ? rows : out}).sum(out_c ? 1 : 0);
    return {d_x, d_w, d_b, torch::Tensor(), torch::Tensor()};
  }
};

// ---- batched matmul ----

/// The operands as the GEMMs read them: a contiguous ([M, K] shared or [N, M, K]), b with unit last
/// stride and a row stride >= P.
struct BatchedOperands {
  torch::Tensor a, b;
  bool shared_a;
  int64_t N, M, K, P, b_batch_stride, ldb;
};

BatchedOperands prepare(const torch::Tensor& a_in, const torch::Tensor& b_in) {
  checkFloat(a_in, "batchedMatmul");
  checkFloat(b_in, "batchedMatmul");
  TORCH_CHECK(b_in.dim() == 3 && (a_in.dim() == 2 || a_in.dim() == 3),
              "auvlab::learning::batchedMatmul: a [N, M, K] or [M, K] and b [N, K, P], got ", a_in.sizes(),
              " and ", b_in.sizes());
  BatchedOperands o;
  o.shared_a = a_in.dim() == 2;
  o.a = a_in.contiguous();
  o.N = b_in.size(0);
  o.K = b_in.size(1);
  o.P = b_in.size(2);
  o.M = a_in.size(a_in.dim() - 2);
  TORCH_CHECK(a_in.size(a_in.dim() - 1) == o.K && (o.shared_a || a_in.size(0) == o.N),
              "auvlab::learning::batchedMatmul: shapes ", a_in.sizes(), " and ", b_in.sizes(),
              " do not match");
  o.b = (b_in.stride(2) == 1 && b_in.stride(1) >= o.P) ? b_in : b_in.contiguous();
  o.b_batch_stride = o.b.stride(0);
  o.ldb = o.b.stride(1);
  return o;
}

torch::Tensor batchedForward(const BatchedOperands& o, const torch::Tensor& bias) {
  torch::Tensor c = torch::empty({o.N, o.M, o.P}, o.a.options());
  const torch::Tensor bias_c = bias.defined() ? bias.contiguous() : bias;
  const float* A = o.a.data_ptr<float>();
  const float* B = o.b.data_ptr<float>();
  float* C = c.data_ptr<float>();
  for (int64_t n = 0; n < o.N; ++n) {
    float* C_n = C + n * o.M * o.P;
    if (bias_c.defined()) fillRows(C_n, o.M, o.P, bias_c.data_ptr<float>() + n * o.P);
    sgemm(false, false, o.M, o.P, o.K, o.shared_a ? A : A + n * o.M * o.K, o.K, B + n * o.b_batch_stride,
          o.ldb, bias_c.defined() ? 1.0f : 0.0f, C_n, o.P);
  }
  return c;
}

struct BatchedMatmulFunction : torch::autograd::Function<BatchedMatmulFunction> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& a, const torch::Tensor& b,
                               const c10::optional<torch::Tensor>& bias) {
    const BatchedOperands o = prepare(a, b);
    ctx->save_for_backward({o.a, o.b});
    ctx->saved_data["bias"] = bias.has_value();
    return batchedForward(o, bias.value_or(torch::Tensor()));
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const BatchedOperands o = prepare(saved[0], saved[1]);
    const torch::Tensor g = grads[0].contiguous();  // dL/dC [N, M, P]
    const float* G = g.data_ptr<float>();
    const float* A = o.a.data_ptr<float>();
    const float* B = o.b.data_ptr<float>();
    torch::Tensor d_a, d_b, d_bias;
    if (ctx->needs_input_grad(0)) {  // dL/dA_n = G_n B_n^T, summed over n when A is shared
      d_a = torch::empty(o.a.sizes(), g.options());
      float* dA = d_a.data_ptr<float>();
      for (int64_t n = 0; n < o.N; ++n)
        sgemm(false, true, o.M, o.K, o.P, G + n * o.M * o.P, o.P, B + n * o.b_batch_stride, o.ldb,
              o.shared_a && n > 0 ? 1.0f : 0.0f, o.shared_a ? dA : dA + n * o.M * o.K, o.K);
    }
    if (ctx->needs_input_grad(1)) {  // dL/dB_n = A_n^T G_n
      d_b = torch::empty({o.N, o.K, o.P}, g.options());
      float* dB = d_b.data_ptr<float>();
      for (int64_t n = 0; n < o.N; ++n)
        sgemm(true, false, o.K, o.P, o.M, o.shared_a ? A : A + n * o.M * o.K, o.K, G + n * o.M * o.P, o.P,
              0.0f, dB + n * o.K * o.P, o.P);
    }
    if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(2)) d_bias = g.sum(1);
    return {d_a, d_b, d_bias};
  }
};

c10::optional<torch::Tensor> optional(const torch::Tensor& t) {
  return t.defined() ? c10::optional<torch::Tensor>(t) : c10::nullopt;
}

bool recordsGradient(std::initializer_list<const torch::Tensor*> inputs) {
  if (!torch::GradMode::is_enabled()) return false;
  for (const torch::Tensor* t : inputs)
    if (t->defined() && t->requires_grad()) return true;
  return false;
}

torch::Tensor linearIn(LinearLayout layout, const torch::Tensor& x, const torch::Tensor& weight,
                       const torch::Tensor& bias) {
  checkFloat(x, "linear");
  checkFloat(weight, "linear");
  const int64_t in = weight.size(1), out = weight.size(0);
  TORCH_CHECK(layout.in_columns ? x.size(0) == in : x.size(-1) == in, "auvlab::learning::linear: input ",
              x.sizes(), " does not match weight ", weight.sizes());
  std::vector<int64_t> out_shape;
  if (layout.in_columns == layout.out_columns) {
    out_shape = x.sizes().vec();
    (layout.in_columns ? out_shape.front() : out_shape.back()) = out;
  } else {
    out_shape = layout.out_columns ? std::vector<int64_t>{out, x.numel() / in}
                                   : std::vector<int64_t>{x.numel() / in, out};
  }
  const torch::Tensor w = weight.contiguous();
  if (recordsGradient({&x, &weight, &bias}))
    return LinearFunction::apply(x, w, optional(bias), out_shape, layout);
  torch::Tensor y = torch::empty(out_shape, x.options());
  linearForward(matrixOf(x, in, layout.in_columns), w, bias, layout, y);
  return y;
}
}  // namespace

torch::Tensor linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  return linearIn({false, false}, x, weight, bias);
}
torch::Tensor linearToColumns(const torch::Tensor& x, const torch::Tensor& weight,
                              const torch::Tensor& bias) {
  return linearIn({false, true}, x, weight, bias);
}
torch::Tensor linearFromColumns(const torch::Tensor& x_t, const torch::Tensor& weight,
                                const torch::Tensor& bias) {
  return linearIn({true, false}, x_t, weight, bias);
}

torch::Tensor batchedMatmul(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& bias) {
  if (recordsGradient({&a, &b, &bias})) return BatchedMatmulFunction::apply(a, b, optional(bias));
  return batchedForward(prepare(a, b), bias);
}

}  // namespace auvlab::learning
