#pragma once
// The continuous action network (Eq. 24-25) written out over contiguous buffers, with its backward:
// c = tanh(W_o relu(W_2 relu(W_1 GRU(x, h_prev) + b_1) + b_2) + b_o) (or without the tanh), every
// product a oneDNN GEMM, the GRU as the experts' kernels: from a zero state (zero_state_gru_kernel.h)
// or, with the stored state, from h_prev (recurrent_gru_kernel.h). The same function as
// ActorImpl's op-by-op form (network.cpp, `NetworkConfig::fused_decision` false), which tests compare
// it with; recorded op by op it was about 25 autograd nodes and a tenth of an update.
//
// Thread safety: reentrant; the module's parameters are only read.

#include <torch/torch.h>

namespace auvlab::dhea {

struct ActorImpl;

/// c [B, |c|] for x [B, in] (the detached z, or s: x gets no gradient and must not require one) and
/// h_prev [B, H] (undefined: a zero state; no gradient either, it is replay's stored state). Records
/// one autograd node when grad mode is on and a parameter requires grad; its backward adds the
/// parameters' gradients to .grad (kernel_support.h). The module must outlive that node's backward.
/// `h_out`, when set, receives the GRU's state h_t (a pass that records nothing only: acting).
torch::Tensor fusedActorForward(ActorImpl& actor, const torch::Tensor& x, const torch::Tensor& h_prev = {},
                                torch::Tensor* h_out = nullptr);

}  // namespace auvlab::dhea
