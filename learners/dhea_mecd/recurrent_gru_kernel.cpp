#include "recurrent_gru_kernel.h"

#include <cstring>

#include "dnnl_gemm.h"
#include "kernel_support.h"
#include "vector_clones.h"

namespace auvlab::dhea::kernels {
namespace {
/// Y [rows, 3H] = bias + X W for one of the cell's two products, in either layout.
void gateProduct(const float* x, int64_t ldx, int64_t rows, int64_t in, const float* weight,
                 const float* bias, int64_t G, bool gates_last, float* y) {
  learning::fillRows(y, rows, G, bias);
  if (gates_last)
    learning::sgemm(false, false, rows, G, in, x, ldx, weight, G, 1.0f, y, G);
  else
    learning::sgemm(false, true, rows, G, in, x, ldx, weight, in, 1.0f, y, G);
}

/// The backward of gateProduct from dY: dW (+)= X^T dY or dY^T X, db += column sums, dX = dY W^T or dY W.
void gateProductBackward(const float* x, int64_t ldx, int64_t rows, int64_t in, const float* weight,
                         int64_t G, bool gates_last, const float* dy, float* d_weight, float* d_bias,
                         float* dx, int64_t ldx_out, float beta) {
  if (d_weight) {
    if (gates_last)
      learning::sgemm(true, false, in, G, rows, x, ldx, dy, G, 1.0f, d_weight, G);
    else
      learning::sgemm(true, false, G, in, rows, dy, G, x, ldx, 1.0f, d_weight, in);
  }
  if (d_bias) learning::addColumnSums(dy, rows, G, d_bias);
  if (!dx) return;
  if (gates_last)
    learning::sgemm(false, true, rows, in, G, dy, G, weight, G, beta, dx, ldx_out);
  else
    learning::sgemm(false, false, rows, in, G, dy, G, weight, in, beta, dx, ldx_out);
}
}  // namespace

void recurrentGruGates(const GruWeights& w, const float* x, int64_t ldx, const float* h_prev, int64_t rows,
                       float* gi, float* gh) {
  const int64_t G = 3 * w.hidden;
  gateProduct(x, ldx, rows, w.input, w.w_ih, w.b_ih, G, w.gates_last, gi);
  gateProduct(h_prev, w.hidden, rows, w.hidden, w.w_hh, w.b_hh, G, w.gates_last, gh);
}

void recurrentGruGatesBackward(const GruWeights& w, const GruGradients& g, const float* x, int64_t ldx,
                               const float* h_prev, int64_t rows, const float* d_gi, const float* d_gh,
                               float* dx, int64_t ldx_out, bool accumulate, float* dh_prev) {
  const int64_t G = 3 * w.hidden;
  gateProductBackward(x, ldx, rows, w.input, w.w_ih, G, w.gates_last, d_gi, g.w_ih, g.b_ih, dx, ldx_out,
                      accumulate ? 1.0f : 0.0f);
  gateProductBackward(h_prev, w.hidden, rows, w.hidden, w.w_hh, G, w.gates_last, d_gh, g.w_hh, g.b_hh,
                      dh_prev, w.hidden, 1.0f);
}

AUVLAB_VECTOR_CLONES RecurrentGruRows recurrentGruRows(const torch::Tensor& gi, const torch::Tensor& gh,
                                                       const torch::Tensor& h_prev) {
  const int64_t M = gi.size(0), H = gi.size(1) / 3;
  RecurrentGruRows a{torch::empty({M, 2 * H}), torch::empty({M, H}), torch::empty({M, H})};
  // Distinct buffers: without __restrict GCC keeps these loops scalar (a store might change an input).
  const float* __restrict GI = data(gi), * __restrict GH = data(gh), * __restrict HP = data(h_prev);
  float* __restrict RU = data(a.ru), * __restrict Nn = data(a.n), * __restrict Hs = data(a.h);
  for (int64_t m = 0; m < M; ++m)
    for (int64_t j = 0; j < 2 * H; ++j) RU[m * 2 * H + j] = GI[m * 3 * H + j] + GH[m * 3 * H + j];
  a.ru.sigmoid_();
  for (int64_t m = 0; m < M; ++m)  // 2 (gi_n + r gh_n), then tanh through one vectorized sigmoid
    for (int64_t j = 0; j < H; ++j)
      Nn[m * H + j] = 2.0f * (GI[m * 3 * H + 2 * H + j] + RU[m * 2 * H + j] * GH[m * 3 * H + 2 * H + j]);
  a.n.sigmoid_();
  for (int64_t m = 0; m < M; ++m)
    for (int64_t j = 0; j < H; ++j) {
      const float n = 2.0f * Nn[m * H + j] - 1.0f;
      Nn[m * H + j] = n;
      Hs[m * H + j] = n + RU[m * 2 * H + H + j] * (HP[m * H + j] - n);
    }
  return a;
}

AUVLAB_VECTOR_CLONES RecurrentGruGateGradients recurrentGruRowsBackward(const RecurrentGruRows& act,
                                                                        const torch::Tensor& gh,
                                                                        const torch::Tensor& h_prev,
                                                                        const torch::Tensor& dh,
                                                                        float* dh_prev) {
  const int64_t M = dh.size(0), H = dh.size(1);
  RecurrentGruGateGradients g{torch::empty({M, 3 * H}), torch::empty({M, 3 * H})};
  const float* __restrict RU = data(act.ru), * __restrict Nn = data(act.n), * __restrict GH = data(gh), * __restrict HP = data(h_prev), * __restrict dH = data(dh);
  float* __restrict dGI = data(g.d_gi), * __restrict dGH = data(g.d_gh);
  for (int64_t m = 0; m < M; ++m)
    for (int64_t j = 0; j < H; ++j) {
      // h = (1 - u) n + u h_prev; n = tanh(gi_n + r gh_n); r and u sigmoids of gi + gh.
      const float r = RU[m * 2 * H + j], u = RU[m * 2 * H + H + j], n = Nn[m * H + j], d = dH[m * H + j];
      const float d_pre = d * (1.0f - u) * (1.0f - n * n);
      const float d_r = d_pre * GH[m * 3 * H + 2 * H + j] * r * (1.0f - r);
      const float d_u = d * (HP[m * H + j] - n) * u * (1.0f - u);
      dGI[m * 3 * H + j] = dGH[m * 3 * H + j] = d_r;
      dGI[m * 3 * H + H + j] = dGH[m * 3 * H + H + j] = d_u;
      dGI[m * 3 * H + 2 * H + j] = d_pre;
      dGH[m * 3 * H + 2 * H + j] = d_pre * r;
    }
  if (dh_prev) {
    float* __restrict dHP = dh_prev;
    for (int64_t k = 0; k < M * H; ++k) dHP[k] += dH[k] * RU[(k / H) * 2 * H + H + k % H];
  }
  return g;
}

RecurrentGruRows recurrentGruForward(const GruWeights& w, const torch::Tensor& x, const torch::Tensor& h_prev,
                                     torch::Tensor* gh_out) {
  const int64_t rows = x.size(0), G = 3 * w.hidden;
  const torch::Tensor gi = torch::empty({rows, G}), gh = torch::empty({rows, G});
  recurrentGruGates(w, data(x), x.size(1), data(h_prev), rows, data(gi), data(gh));
  if (gh_out) *gh_out = gh;
  return recurrentGruRows(gi, gh, h_prev);
}

void recurrentGruBackward(const GruWeights& w, const GruGradients& g, const RecurrentGruRows& act,
                          const torch::Tensor& gh, const torch::Tensor& x, const torch::Tensor& h_prev,
                          const torch::Tensor& dh, float* dx, float* dh_prev) {
  const int64_t rows = dh.size(0), H = w.hidden;
  if (dh_prev) std::memset(dh_prev, 0, sizeof(float) * static_cast<std::size_t>(rows * H));
  const RecurrentGruGateGradients d = recurrentGruRowsBackward(act, gh, h_prev, dh, dh_prev);
  recurrentGruGatesBackward(w, g, data(x), x.size(1), data(h_prev), rows, data(d.d_gi), data(d.d_gh), dx,
                            w.input, false, dh_prev);
}

}  // namespace auvlab::dhea::kernels
