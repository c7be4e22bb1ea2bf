#pragma once
// A small, fully specified random number generator (xoshiro256** seeded by splitmix64) with its own
// normal and uniform draws. We do not use std::normal_distribution: its algorithm is left to the
// standard library, and a run must reproduce bit for bit wherever auvlab is rebuilt. The state is a
// plain value, so checkpoints can store it and clones are independent copies.
//
// Thread safety: a Rng is a value; do not share one instance between threads.

#include <array>
#include <cstdint>
#include <string>

namespace auvlab {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed);

  /// Next raw 64-bit value.
  std::uint64_t next();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n) (n > 0), without modulo bias.
  std::uint64_t below(std::uint64_t n);
  /// Standard normal N(0, 1) (Marsaglia polar method; the spare value is part of the state).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

  /// A seed for an independent sub-stream, derived from this generator's seed and a label, so that
  /// adding a consumer to one component never shifts the random numbers of another.
  static std::uint64_t derive(std::uint64_t seed, std::string_view label);

  /// Serialization of the whole state (for checkpoints): 4 words, the spare normal and its flag.
  std::string serialize() const;
  void deserialize(const std::string& text);

  bool operator==(const Rng& other) const = default;

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace auvlab
