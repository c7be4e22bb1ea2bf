#pragma once
// The gate and the experts (Sec. 5.2, Eq. 26-29) written out over contiguous buffers: Q_final for every
// maneuver with its backward (the online pass of an update; the target pass and acting without
// autograd), with zero-state GRUs or recurrent ones from the stored state h_{t-1}
// (recurrent_gru_kernel.h); for zero-state GRUs also MP-DQN's multi-pass Q without autograd and Q of
// the replayed maneuver with dQ/dc by forward-mode differentiation (the actor's step with masking); for
// recurrent ones the experts' next state and Q over the whole c with dQ/dc in reverse mode (the
// actor's step without masking). The weights are a plain struct (kernel_weights.h). The same functions
// as the experts' autograd forms (ExpertsImpl in network.h), which tests compare them with.
//
// Each expert runs only on the rows whose Top-k set holds it (k of N experts per row, as a sparse
// mixture of experts is meant to run): the op-by-op forms evaluate every expert on every row and give
// the unselected ones weight 0, which is the same Q and the same gradients. Every product is a oneDNN
// GEMM on one expert's block of rows; the nonlinearities run once over all blocks (sigmoids as ATen's
// vectorized kernel, tanh as 2 sigmoid(2x) - 1 as fastTanh computes it).
//
// Thread safety: reentrant; the weights are only read.

#include <torch/torch.h>

#include <utility>

#include "kernel_weights.h"

namespace auvlab::dhea {

using kernels::ExpertWeights;

/// The GRU form of ExpertWeights: recurrent (Eq. 28 from h_{t-1}) or zero-state, picked once when the
/// model lists its weights.
const kernels::ExpertGruForm& expertGru(bool recurrent);

/// The gate's input (GateForm): z layer-normalized without affine parameters, or z as Eq. 26 writes it.
const kernels::GateInput& gateInput(bool normalized);

/// Q_final(z, d, c) for every d, [B, |D|], and the gate weights alpha, [B, N] (ExpertsImpl::forward);
/// given `taken` [B], only Q_final(z_j, d_j, c_j), [B]. Recurrent GRUs (ExpertWeights::recurrent)
/// step from h_prev [N, B, H] (zeros when undefined); zero-state ones take none. Records one autograd
/// node for z and the parameters when grad mode is on and one of them requires grad; its backward adds
/// the parameters' gradients to .grad (kernel_support.h). c and h_prev get no gradient (they must not
/// require one). The weights must outlive that node's backward pass.
std::pair<torch::Tensor, torch::Tensor> fusedExpertsForward(const ExpertWeights& experts,
                                                            const torch::Tensor& z, const torch::Tensor& c,
                                                            const torch::Tensor& taken = {},
                                                            const torch::Tensor& h_prev = {});

/// The recurrent experts' next state h_t [N, B, H] for every expert on every row (ExpertsImpl::nextState),
/// from h_prev [N, B, H], without autograd.
torch::Tensor fusedExpertStates(const ExpertWeights& experts, const torch::Tensor& z, const torch::Tensor& c,
                                const torch::Tensor& h_prev);

/// ExpertsImpl::takenWithActionGradient for recurrent GRUs: Q_final(z_j, d_j, c_j) over the whole c, [B],
/// and dQ/dc, [B, |c|], by reverse mode without autograd.
std::pair<torch::Tensor, torch::Tensor> fusedTakenWithActionGradient(const ExpertWeights& experts,
                                                                     const torch::Tensor& z,
                                                                     const torch::Tensor& c,
                                                                     const torch::Tensor& d,
                                                                     const torch::Tensor& h_prev);

/// ExpertsImpl::maskedQ for zero-state GRUs, without autograd: Q_final(z, d, c) with maneuver
/// d seeing only c_d, [B, |D|], and alpha, [B, N].
std::pair<torch::Tensor, torch::Tensor> fusedMaskedQ(const ExpertWeights& experts, const torch::Tensor& z,
                                                     const torch::Tensor& c);

/// ExpertsImpl::takenWithParameterGradient: Q_final(z_j, d_j, c_j) with row j seeing only c_{j,d_j},
/// [B], and dQ/dc, [B, |c|] (zero except column d_j), without autograd.
std::pair<torch::Tensor, torch::Tensor> fusedTakenWithParameterGradient(const ExpertWeights& experts,
                                                                        const torch::Tensor& z,
                                                                        const torch::Tensor& c,
                                                                        const torch::Tensor& d);

}  // namespace auvlab::dhea
