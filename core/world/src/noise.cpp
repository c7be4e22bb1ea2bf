#include "auvlab/world/noise.h"

#include <cmath>
#include <string>

#include "auvlab/common/math.h"

namespace auvlab {

double VehicleNoise::variance(double speed) const {
  return c_.sigma0 * c_.sigma0 * std::pow(std::max(speed, 0.0) / c_.v0_mps, c_.alpha_v) *
         std::pow(c_.density / c_.rho0, c_.alpha_rho);
}

double BiologicalNoise::symmetricStable(double alpha, double gamma, Rng& rng) {
  // V ~ U(-pi/2, pi/2), W ~ Exp(1); for beta = 0 the CMS formula reduces to
  // X = sin(alpha V) / cos(V)^(1/alpha) * (cos((1 - alpha) V) / W)^((1 - alpha) / alpha).
  double u = rng.uniform();
  while (u == 0.0) u = rng.uniform();
  const double v = kPi * (u - 0.5);
  double e = rng.uniform();
  while (e == 0.0) e = rng.uniform();
  const double w = -std::log(e);
  if (alpha == 1.0) return gamma * std::tan(v);
  const double x = std::sin(alpha * v) / std::pow(std::cos(v), 1.0 / alpha) *
                   std::pow(std::cos((1.0 - alpha) * v) / w, (1.0 - alpha) / alpha);
  return gamma * x;
}

GeologicalNoise::GeologicalNoise(const GeologicalNoiseConfig& c) : c_(c) {
  h_.resize(static_cast<std::size_t>(c.filter_length));
  h_[0] = 1.0;
  for (std::size_t k = 1; k < h_.size(); ++k)
    h_[k] = h_[k - 1] * (static_cast<double>(k) - 1.0 + c.beta / 2.0) / static_cast<double>(k);
  history_.assign(h_.size(), 0.0);
}

void GeologicalNoise::reset(std::uint64_t seed) {
  rng_.reseed(seed);
  // Fill the filter memory, so the first sample is already drawn from the (truncated) stationary law.
  for (auto& w : history_) w = rng_.normal();
  head_ = 0;
}

double GeologicalNoise::sample() {
  head_ = (head_ == 0 ? history_.size() : head_) - 1;
  history_[head_] = rng_.normal();
  double acc = 0.0;
  const std::size_t n = history_.size();
  // y(t) = sum_k h_k w(t - k): history_[head_] is w(t), history_[head_ + k mod n] is w(t - k).
  const std::size_t first = n - head_;
  for (std::size_t k = 0; k < first; ++k) acc += h_[k] * history_[head_ + k];
  for (std::size_t k = first; k < n; ++k) acc += h_[k] * history_[k - first];
  return c_.sigma * acc;
}

void TurbulenceNoise::reset(std::uint64_t seed) {
  rng_.reseed(seed);
  state_ = 0.0;
}

double TurbulenceNoise::sigma(double u) const {
  return c_.sigma0 * std::pow(std::max(u, c_.u_min_mps) / c_.u0_mps, c_.alpha_u);
}

double TurbulenceNoise::sample(double u) {
  state_ = c_.rho * state_ + sigma(u) * rng_.normal();
  return state_;
}

void NoiseChannel::reset(std::uint64_t seed, std::string_view label) {
  const std::string base(label);
  veh_.reset(Rng::derive(seed, base + "/vehicle"));
  bio_.reset(Rng::derive(seed, base + "/biological"));
  geo_.reset(Rng::derive(seed, base + "/geological"));
  turb_.reset(Rng::derive(seed, base + "/turbulence"));
}

NoiseSample NoiseChannel::sample(double vehicle_speed, double turbulence_speed) {
  if (!enabled_) return {};
  NoiseSample n;
  n.veh = veh_.sample(vehicle_speed);
  n.bio = bio_.sample();
  n.geo = geo_.sample();
  n.turb = turb_.sample(turbulence_speed);
  return n;
}

}  // namespace auvlab
