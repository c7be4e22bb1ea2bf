#pragma once
// A recurrent GRU cell, h = GRU(x, h_prev) (Eq. 24 and 28 with the stored state of replay), written
// out over raw float32 rows, forward and backward, for the written-out experts (one weight set per
// expert, over that expert's block of rows) and actor (one weight set). PyTorch's r, u, n gate order
// and formulas, as torch::nn::GRUCell computes them:
//   gi = W_ih x + b_ih,  gh = W_hh h_prev + b_hh                  (oneDNN GEMMs, learning::sgemm)
//   r, u = sigma(gi_r + gh_r, gi_u + gh_u),  n = tanh(gi_n + r gh_n),  h = (1 - u) n + u h_prev
// with the sigmoids as ATen's vectorized kernel and tanh as 2 sigmoid(2x) - 1 (fastTanh's form). The
// weights are plain pointers with their layout (GruWeights), not a module: the kernel knows nothing of
// the networks. Split in two levels so the experts can run the products per expert block and the
// elementwise cell once over all blocks: the gates (recurrentGruGates / recurrentGruGatesBackward) and
// the cell on rows of gates (recurrentGruRows / recurrentGruRowsBackward).
//
// Thread safety: reentrant; the weights are only read, the gradients' buffers belong to the caller.

#include <torch/torch.h>

#include <cstdint>

namespace auvlab::dhea::kernels {

/// One GRU cell's parameters as raw float32 buffers. gates_last: W_ih [input, 3H] and W_hh [H, 3H]
/// (the experts' batched layout, rows beyond `input` ignored); else torch::nn::GRUCell's [3H, input]
/// and [3H, H]. Biases 3H floats each.
struct GruWeights {
  const float* w_ih;
  const float* w_hh;
  const float* b_ih;
  const float* b_hh;
  int64_t input, hidden;
  bool gates_last;
};

/// Where a backward pass adds the gradients of a GruWeights, in its layout; null: not wanted.
struct GruGradients {
  float* w_ih = nullptr;
  float* w_hh = nullptr;
  float* b_ih = nullptr;
  float* b_hh = nullptr;
};

/// gi [rows, 3H] and gh [rows, 3H] for x [rows, input] (row stride ldx) and h_prev [rows, H] (contiguous).
void recurrentGruGates(const GruWeights& w, const float* x, int64_t ldx, const float* h_prev, int64_t rows,
                       float* gi, float* gh);

/// The gates' backward from d_gi, d_gh [rows, 3H]: adds the weights' and biases' gradients to g (those
/// not null); dx [rows, input] (row stride ldx_out) = d_gi W_ih, added to when `accumulate`, unless dx
/// is null; adds d_gh W_hh to dh_prev [rows, H] unless null.
void recurrentGruGatesBackward(const GruWeights& w, const GruGradients& g, const float* x, int64_t ldx,
                               const float* h_prev, int64_t rows, const float* d_gi, const float* d_gh,
                               float* dx, int64_t ldx_out, bool accumulate, float* dh_prev);

/// The cell's activations over rows of gates: ru = sigma(gi + gh) [M, 2H] (r, then u), n [M, H] and the
/// state h [M, H].
struct RecurrentGruRows {
  torch::Tensor ru, n, h;
};

/// The cell over gi, gh [M, 3H] and h_prev [M, H] (contiguous).
RecurrentGruRows recurrentGruRows(const torch::Tensor& gi, const torch::Tensor& gh,
                                  const torch::Tensor& h_prev);

/// The gates' gradients from dL/dh.
struct RecurrentGruGateGradients {
  torch::Tensor d_gi, d_gh;  // [M, 3H] each
};

/// The cell's backward from dh [M, H], given its activations, gh and h_prev: dL/dgi and dL/dgh; adds
/// dL/dh_prev's direct part (u dh) to dh_prev [M, H] unless null.
RecurrentGruGateGradients recurrentGruRowsBackward(const RecurrentGruRows& act, const torch::Tensor& gh,
                                                   const torch::Tensor& h_prev, const torch::Tensor& dh,
                                                   float* dh_prev);

/// One weight set over all rows: the gates and the cell. `gh_out` receives gh (the backward needs it).
RecurrentGruRows recurrentGruForward(const GruWeights& w, const torch::Tensor& x, const torch::Tensor& h_prev,
                                     torch::Tensor* gh_out);

/// recurrentGruForward's backward from dh: the parameters' gradients into g, dx [rows, input] unless
/// null, dh_prev [rows, H] (both terms, written, not added) unless null.
void recurrentGruBackward(const GruWeights& w, const GruGradients& g, const RecurrentGruRows& act,
                          const torch::Tensor& gh, const torch::Tensor& x, const torch::Tensor& h_prev,
                          const torch::Tensor& dh, float* dx, float* dh_prev);

}  // namespace auvlab::dhea::kernels
