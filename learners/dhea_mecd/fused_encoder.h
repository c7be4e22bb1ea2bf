#pragma once
// The DHEA encoder (Sec. 5.1, Eq. 12-23) as one autograd node with its backward written out: the same
// function as EncoderImpl's op-by-op form (network.cpp, `NetworkConfig::fused_encoder` false), with
// every product a oneDNN GEMM on contiguous row-major buffers, the normalizations, the attention and
// the cheap activations as loops over them, and GELU and Swish as ATen's vectorized kernels. Recorded
// op by op, the encoder was about 150 autograd nodes and half of an update's time, nearly all of it
// per-op overhead on batch-64 tensors (docs/dhea-mecd.md, "How an update is computed"); tests compare
// the two forms' values, every parameter's gradient and the BatchNorm statistics.
//
// Thread safety: as the module's own forward (one pass at a time per encoder: a training pass draws
// dropout from the encoder's generator and updates its BatchNorm statistics).

#include <torch/torch.h>

namespace auvlab::dhea {

struct EncoderImpl;

/// z = encoder(s), [B, z_dim] for s [B, S] in the encoders' column order (EncoderImpl::grouped), for the
/// DHEA encoder (not the flat ablation). In training mode with dropout drawn from encoder.generator and
/// BatchNorm on the batch's statistics (updating the running ones), as the op-by-op form; else neither.
/// Records one autograd node when grad mode is on and a parameter requires grad. The encoder must
/// outlive that node's backward pass.
torch::Tensor fusedEncoderForward(EncoderImpl& encoder, const torch::Tensor& s);

}  // namespace auvlab::dhea
