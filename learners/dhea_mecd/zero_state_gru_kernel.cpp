#include "zero_state_gru_kernel.h"

#include "dnnl_gemm.h"
#include "kernel_support.h"
#include "vector_clones.h"

namespace auvlab::dhea::kernels {

void foldGateBias(const float* b_ih, const float* b_hh, int64_t hidden, float* fold) {
  for (int64_t j = 0; j < 3 * hidden; ++j) fold[j] = b_ih[j] + (j < 2 * hidden ? b_hh[j] : 0.0f);
}

void foldGateBiasBackward(const float* d_gates, int64_t rows, int64_t hidden, float* d_b_ih, float* d_b_hh) {
  learning::addColumnSums(d_gates, rows, 3 * hidden, d_b_ih);
  learning::addColumnSums(d_gates, rows, 2 * hidden, d_b_hh, 3 * hidden);
}

AUVLAB_VECTOR_CLONES ZeroStateGruRows zeroStateGruRows(const torch::Tensor& gates, const float* b_hh,
                                                       int64_t hidden, BiasRows rows) {
  const int64_t M = gates.size(0), H = hidden;
  ZeroStateGruRows g{at::sigmoid(gates.narrow(1, 0, 2 * H)).contiguous(), torch::empty({M, H}),
                     torch::empty({M, H})};
  // Distinct buffers: without __restrict GCC keeps these loops scalar (a store might change an input).
  const float* __restrict G = data(gates), * __restrict RU = data(g.ru);
  float* __restrict Nn = data(g.n), * __restrict Hs = data(g.h);
  for (int64_t m = 0; m < M; ++m) {  // 2 (g_n + r b_hn), then tanh through one vectorized sigmoid
    const float* __restrict b_hn = b_hh + rows(m) * 3 * H + 2 * H;
    for (int64_t j = 0; j < H; ++j)
      Nn[m * H + j] = 2.0f * (G[m * 3 * H + 2 * H + j] + RU[m * 2 * H + j] * b_hn[j]);
  }
  g.n.sigmoid_();
  for (int64_t m = 0; m < M; ++m)
    for (int64_t j = 0; j < H; ++j) {
      const float n = 2.0f * Nn[m * H + j] - 1.0f;
      Nn[m * H + j] = n;
      Hs[m * H + j] = n - RU[m * 2 * H + H + j] * n;
    }
  return g;
}

AUVLAB_VECTOR_CLONES torch::Tensor zeroStateGruBackward(const ZeroStateGruRows& act, const torch::Tensor& dh,
                                                        const float* b_hh, float* d_b_hh, int64_t hidden,
                                                        BiasRows rows) {
  const int64_t H = hidden, M = dh.size(0);
  torch::Tensor d_gates = torch::empty({M, 3 * H});
  const float* __restrict RU = data(act.ru), * __restrict Nn = data(act.n), * __restrict dH = data(dh);
  float* __restrict dG = data(d_gates);
  for (int64_t m = 0; m < M; ++m) {
    const float* __restrict b_hn = b_hh + rows(m) * 3 * H + 2 * H;
    float* __restrict d_b_hn = d_b_hh + rows(m) * 3 * H + 2 * H;
    for (int64_t j = 0; j < H; ++j) {  // h = (1 - u) n, n = tanh(g_n + r b_hn), r and u sigmoids
      const float r = RU[m * 2 * H + j], u = RU[m * 2 * H + H + j], n = Nn[m * H + j], d = dH[m * H + j];
      const float d_pre = d * (1.0f - u) * (1.0f - n * n);
      dG[m * 3 * H + 2 * H + j] = d_pre;
      dG[m * 3 * H + j] = d_pre * b_hn[j] * r * (1.0f - r);
      dG[m * 3 * H + H + j] = -d * n * u * (1.0f - u);
      d_b_hn[j] += d_pre * r;
    }
  }
  return d_gates;
}

}  // namespace auvlab::dhea::kernels
