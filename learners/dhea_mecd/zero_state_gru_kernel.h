#pragma once
// A zero-state GRU cell (PyTorch's r, u, n gate order, h_{t-1} = 0) over rows of precomputed input
// gates, forward and backward, for the written-out experts (one bias row per expert) and actor (one
// bias row). The same formulas as zeroStateGru (network.h): r, u = sigma(g_r, g_u),
// n = tanh(g_n + r b_hn), h = n - u n; sigmoids as ATen's vectorized kernel, tanh as 2 sigmoid(2x) - 1.
//
// Thread safety: reentrant.

#include <torch/torch.h>

#include <cstdint>

namespace auvlab::dhea::kernels {

/// Which bias row of b_hh [blocks, 3H] row m of the gates uses: block[m / per], or row 0 without a table.
struct BiasRows {
  const int64_t* block = nullptr;
  int64_t per = 1;
  int64_t operator()(int64_t m) const { return block ? block[m / per] : 0; }
};

/// The cell's activations over gates [M, 3H]: ru [M, 2H], n [M, H] and the state h [M, H].
struct ZeroStateGruRows {
  torch::Tensor ru, n, h;
};

/// The gates' bias with h_{t-1} = 0 (foldRecurrentBias in network.h, on raw rows): b_ih + b_hh for r and
/// u, b_ih alone for n, whose b_hh part is scaled by r in the cell. Writes 3H floats to `fold`.
void foldGateBias(const float* b_ih, const float* b_hh, int64_t hidden, float* fold);

/// foldGateBias's backward: adds the column sums of d_gates [rows, 3H] to d_b_ih (3H) and those of
/// its r and u part to d_b_hh (the first 2H).
void foldGateBiasBackward(const float* d_gates, int64_t rows, int64_t hidden, float* d_b_ih, float* d_b_hh);

ZeroStateGruRows zeroStateGruRows(const torch::Tensor& gates, const float* b_hh, int64_t hidden,
                                  BiasRows rows);

/// dL/d(gates) [M, 3H] from dL/dh [M, H]; adds b_hn's gradient (the candidate's part of b_hh) to d_b_hh.
torch::Tensor zeroStateGruBackward(const ZeroStateGruRows& act, const torch::Tensor& dh, const float* b_hh,
                                   float* d_b_hh, int64_t hidden, BiasRows rows);

}  // namespace auvlab::dhea::kernels
