#pragma once
// The four underwater noise processes of Sec. 3.2, each a small class with its own parameters and its
// own seeded generator. They are discrete-time processes sampled once per decision step.
//
// Thread safety: each instance is a value with its own state; do not share one between threads.

#include <cstdint>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/scene/scene_types.h"

namespace auvlab {

/// Vehicle-induced noise (Eq. 5-6): zero-mean Gaussian with variance
/// sigma0^2 (v_s / v0)^alpha_v (rho_N / rho0)^alpha_rho.
class VehicleNoise {
 public:
  explicit VehicleNoise(const VehicleNoiseConfig& c) : c_(c) {}
  void reset(std::uint64_t seed) { rng_.reseed(seed); }
  double variance(double speed) const;
  double sample(double speed) { return std::sqrt(variance(speed)) * rng_.normal(); }

 private:
  VehicleNoiseConfig c_;
  Rng rng_;
};

/// Biological noise (Eq. 7): symmetric alpha-stable S(alpha, gamma, 0), drawn by the
/// Chambers-Mallows-Stuck method (Chambers, Mallows and Stuck 1976, JASA 71(354)).
class BiologicalNoise {
 public:
  explicit BiologicalNoise(const BiologicalNoiseConfig& c) : c_(c) {}
  void reset(std::uint64_t seed) { rng_.reseed(seed); }
  double sample() { return symmetricStable(c_.alpha, c_.gamma, rng_); }
  /// One S(alpha, gamma, 0) draw; alpha = 2 gives N(0, 2 gamma^2).
  static double symmetricStable(double alpha, double gamma, Rng& rng);

 private:
  BiologicalNoiseConfig c_;
  Rng rng_;
};

/// Geological noise (Eq. 8-9): white Gaussian noise through the shaping filter of Kasdin (1995,
/// Proc. IEEE 83(5)): h_0 = 1, h_k = h_{k-1} (k - 1 + beta/2) / k, whose infinite version has
/// |H(omega)|^2 = |2 sin(omega/2)|^-beta ~ omega^-beta. We truncate it to `filter_length` taps (a FIR
/// over a ring buffer of past excitations), which flattens the spectrum below omega ~ 2 pi / length.
class GeologicalNoise {
 public:
  explicit GeologicalNoise(const GeologicalNoiseConfig& c);
  void reset(std::uint64_t seed);
  double sample();
  const std::vector<double>& taps() const { return h_; }

 private:
  GeologicalNoiseConfig c_;
  std::vector<double> h_;
  std::vector<double> history_;  // ring buffer of past white samples
  std::size_t head_ = 0;
  Rng rng_;
};

/// Turbulence-induced noise (Eq. 10): AR(1) n(t) = rho n(t-1) + sigma(U) eps(t), with
/// sigma(U) = sigma0 (U / U0)^alpha_u. U is the local current speed (floored at u_min), which varies
/// slowly, as the paper's locally stationary model assumes.
class TurbulenceNoise {
 public:
  explicit TurbulenceNoise(const TurbulenceNoiseConfig& c) : c_(c) {}
  void reset(std::uint64_t seed);
  double sigma(double u) const;
  double sample(double u);

 private:
  TurbulenceNoiseConfig c_;
  double state_ = 0.0;
  Rng rng_;
};

/// n(t) = [n_veh, n_bio, n_geo, n_turb] (Eq. 4).
struct NoiseSample {
  double veh = 0, bio = 0, geo = 0, turb = 0;
  double sum() const { return veh + bio + geo + turb; }
};

/// One channel's four sources, seeded independently from one seed and the channel's label.
class NoiseChannel {
 public:
  explicit NoiseChannel(const NoiseConfig& c)
      : enabled_(c.enabled), veh_(c.vehicle), bio_(c.biological), geo_(c.geological), turb_(c.turbulence) {}
  void reset(std::uint64_t seed, std::string_view label);
  NoiseSample sample(double vehicle_speed, double turbulence_speed);

 private:
  bool enabled_;
  VehicleNoise veh_;
  BiologicalNoise bio_;
  GeologicalNoise geo_;
  TurbulenceNoise turb_;
};

}  // namespace auvlab
