#pragma once
// The continuous action network (Eq. 24-25) written out over contiguous buffers, with its backward:
// c = tanh(W_o relu(W_2 relu(W_1 GRU(x, h_prev) + b_1) + b_2) + b_o) (or without the tanh), every
// product a oneDNN GEMM, the GRU as the experts' kernels: from a zero state (zero_state_gru_kernel.h)
// or, with the stored state, from h_prev (recurrent_gru_kernel.h). The weights are a plain struct
// (kernel_weights.h). The same function as the actor's autograd form (ActorImpl in network.h), which
// tests compare it with; recorded op by op it was about 25 autograd nodes and a tenth of an update.
//
// Thread safety: reentrant; the weights are only read.

#include <torch/torch.h>

#include "kernel_weights.h"

namespace auvlab::dhea {

/// The output bound of ActorWeights: Eq. 25's tanh, or none (`actor_output: inverting_gradients`).
const kernels::ActorBound& actorBound(bool tanh_output);
/// The GRU form of ActorWeights: recurrent (Eq. 24 from the stored h_prev, which every pass must be
/// given), or from a zero state (h_prev not read).
const kernels::ActorGruForm& actorGru(bool recurrent);

/// c [B, |c|] for x [B, in] (the detached z, or s: x gets no gradient and must not require one) and
/// h_prev [B, H] (a recurrent actor's h_{t-1}, read as ActorWeights::gru says; no gradient either, it is
/// replay's stored state). Records
/// one autograd node when grad mode is on and a parameter requires grad; its backward adds the
/// parameters' gradients to .grad (kernel_support.h). The weights must outlive that node's backward.
/// `h_out`, when set, receives the GRU's state h_t (a pass that records nothing only: acting).
torch::Tensor fusedActorForward(const kernels::ActorWeights& actor, const torch::Tensor& x,
                                const torch::Tensor& h_prev = {}, torch::Tensor* h_out = nullptr);

}  // namespace auvlab::dhea
