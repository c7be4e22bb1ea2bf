#include "dropout_mask.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>

namespace auvlab::dhea {

torch::Tensor dropoutMask(at::IntArrayRef sizes, double p, at::Generator& generator) {
  // One 64-bit draw from the generator (saved in checkpoints) seeds a counter-based stream:
  // splitmix64 of (seed + i) gives four 16-bit uniforms for elements 4i..4i+3. bernoulli_ in this
  // LibTorch draws element by element: 150 us for 25,000 floats, against about 20 us here.
  std::uint64_t seed;
  {
    std::lock_guard<std::mutex> lock(generator.mutex());
    seed = generator.get<at::CPUGeneratorImpl>()->random64();
  }
  const auto drop_below = static_cast<std::uint32_t>(std::lround(p * 65536.0));
  const float keep = static_cast<float>(1.0 / (1.0 - p));
  torch::Tensor mask = torch::empty(sizes, torch::kFloat32);
  float* m = mask.data_ptr<float>();
  const int64_t n = mask.numel();
  for (int64_t i = 0; 4 * i < n; ++i) {
    std::uint64_t r = seed + static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull;  // splitmix64
    r = (r ^ (r >> 30)) * 0xBF58476D1CE4E5B9ull;
    r = (r ^ (r >> 27)) * 0x94D049BB133111EBull;
    r ^= r >> 31;
    for (int64_t j = 4 * i; j < std::min(n, 4 * i + 4); ++j, r >>= 16)
      m[j] = (r & 0xFFFFu) < drop_below ? 0.0f : keep;
  }
  return mask;
}

}  // namespace auvlab::dhea
