#pragma once
// The DHEA encoder (Sec. 5.1, Eq. 12-23) as one autograd node with its backward written out, on the
// weights as a plain struct (kernel_weights.h): the same function as the op-by-op reference the tests
// keep (tests/unit/dhea_reference.h), with
// every product a oneDNN GEMM on contiguous row-major buffers, the normalizations, the attention and
// the cheap activations as loops over them, and GELU and Swish as ATen's vectorized kernels. Recorded
// op by op, the encoder was about 150 autograd nodes and half of an update's time, nearly all of it
// per-op overhead on batch-64 tensors (docs/dhea-mecd.md, "How an update is computed"); tests compare
// the two forms' values, every parameter's gradient and the BatchNorm statistics.
//
// Thread safety: one pass at a time per weight set (a training pass draws dropout from the generator
// and updates the BatchNorm statistics).

#include <torch/torch.h>

#include "kernel_weights.h"

namespace auvlab::dhea {

/// z = encoder(s), [B, z_dim] for s [B, S] in the encoders' column order (DheaEncoderImpl::grouped).
/// `training`: dropout drawn from `generator` and BatchNorm on the batch's statistics (updating the
/// running ones), as the op-by-op form; else neither. Records one autograd node when grad mode is on
/// and a parameter requires grad. The weights must outlive that node's backward pass.
torch::Tensor fusedEncoderForward(const kernels::EncoderWeights& encoder, const torch::Tensor& s,
                                  bool training, at::Generator& generator);

}  // namespace auvlab::dhea
