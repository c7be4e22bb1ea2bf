#pragma once
// The DHEA-MECD networks recorded op by op with LibTorch's autograd, from the modules' parameters
// (network.h): the reference the written-out kernels (fused_encoder.h, fused_experts.h,
// fused_actor.h) are checked against in test_dhea_network. The same functions as the kernels, with
// other summation orders; dropout draws the same masks from the same stream.
//
// Thread safety: as the modules (one pass at a time per module).

#include <torch/torch.h>

#include <utility>

#include "network.h"

namespace auvlab::dhea::reference {

/// The token sequence T (Eq. 17), [4, batch, n].
torch::Tensor tokens(DheaEncoderImpl& encoder, const torch::Tensor& s);
/// z (Eq. 12-23), [batch, z_dim]: dropout from encoder.generator and BatchNorm on the batch's
/// statistics in training mode, neither in evaluation mode.
torch::Tensor encode(DheaEncoderImpl& encoder, const torch::Tensor& s);

/// c (Eq. 24-25) for x [B, in] from h_prev [B, H] (undefined: a zero state); h_out receives h_t.
torch::Tensor act(ActorImpl& actor, const torch::Tensor& x, const torch::Tensor& h_prev = {},
                  torch::Tensor* h_out = nullptr);

/// Q_final(z, d, c) for every d (Eq. 29), [B, |D|], and alpha (Eq. 27): every expert on every row,
/// weighted by alpha (zero outside the Top-k set).
torch::Tensor qFinal(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                     torch::Tensor* alpha_out = nullptr, const ExpertState* state = nullptr);
/// qFinal's column d_j per row, [B].
torch::Tensor takenQ(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                     const torch::Tensor& d, const ExpertState* state = nullptr);
/// Q_final with maneuver d seeing only c_d, [B, |D|].
torch::Tensor maskedQ(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                      torch::Tensor* alpha_out = nullptr, const ExpertState* state = nullptr);
/// Q_final(z_j, d_j, c_j) with row j seeing only c_{j,d_j}, [B], and dQ/dc, [B, |c|], by forward mode
/// op by op (zero-state GRUs).
std::pair<torch::Tensor, torch::Tensor> takenWithParameterGradient(ExpertsImpl& experts,
                                                                   const torch::Tensor& z,
                                                                   const torch::Tensor& c,
                                                                   const torch::Tensor& d);
/// Q_final(z_j, d_j, c_j) over the whole c, [B], and dQ/dc, [B, |c|], by autograd through takenQ.
std::pair<torch::Tensor, torch::Tensor> takenWithActionGradient(ExpertsImpl& experts, const torch::Tensor& z,
                                                                const torch::Tensor& c,
                                                                const torch::Tensor& d,
                                                                const ExpertState& state);
/// Every expert's h_t [N, B, H] from h_{t-1} for the action c (recurrent GRUs).
torch::Tensor nextState(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                        const torch::Tensor& h_prev);

}  // namespace auvlab::dhea::reference
