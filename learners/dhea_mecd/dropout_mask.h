#pragma once
// The dropout mask of the DHEA encoder's feed-forward and projection blocks (Eq. 21-22), shared by
// the autograd form (network.h: fastDropout) and the written-out encoder (fused_encoder.h), so both
// draw the same mask from the same stream.
//
// Thread safety: as the generator (locked for its one draw).

#include <torch/torch.h>

namespace auvlab::dhea {

/// Inverted dropout's multiplier for a tensor of `sizes`: 0 or 1 / (1 - p) per element, from one draw
/// of `generator`.
torch::Tensor dropoutMask(at::IntArrayRef sizes, double p, at::Generator& generator);

}  // namespace auvlab::dhea
