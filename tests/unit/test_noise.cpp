// Each noise process of Sec. 3.2 against its defining statistics. Sample sizes and tolerances are set
// so that a correct implementation fails with negligible probability (several standard errors).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <vector>

#include "auvlab/world/noise.h"

using namespace auvlab;

namespace {
double variance(const std::vector<double>& x) {
  const double m = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / (x.size() - 1);
}

/// Least-squares slope of y on x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = x.size();
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n,
               my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxy / sxx;
}
}  // namespace

TEST(VehicleNoise, VarianceScalesWithSpeedAndDensity) {
  VehicleNoiseConfig c;
  c.sigma0 = 0.5;
  c.v0_mps = 1.0;
  c.alpha_v = 2.0;
  c.density = 2.0;
  c.rho0 = 1.0;
  c.alpha_rho = 1.0;
  VehicleNoise n(c);
  EXPECT_DOUBLE_EQ(n.variance(1.0), 0.25 * 2.0);
  EXPECT_DOUBLE_EQ(n.variance(2.0), 0.25 * 4.0 * 2.0);
  EXPECT_DOUBLE_EQ(n.variance(0.0), 0.0);
  n.reset(3);
  for (double speed : {0.5, 1.0, 2.0}) {
    std::vector<double> x(40000);
    for (auto& v : x) v = n.sample(speed);
    // The sample variance of 40k Gaussians has relative standard error sqrt(2/40k) = 0.7%.
    EXPECT_NEAR(variance(x) / n.variance(speed), 1.0, 0.04) << "speed " << speed;
  }
}

TEST(BiologicalNoise, AlphaTwoIsGaussianWithVarianceTwoGammaSquared) {
  Rng rng(5);
  std::vector<double> x(40000);
  for (auto& v : x) v = BiologicalNoise::symmetricStable(2.0, 0.3, rng);
  EXPECT_NEAR(variance(x), 2 * 0.09, 0.18 * 0.04);
}

TEST(BiologicalNoise, TailIndexMatchesAlpha) {
  // P(|X| > x) ~ C x^-alpha for large x: the Hill estimator over the top order statistics recovers alpha.
  for (double alpha : {1.3, 1.7}) {
    Rng rng(11);
    std::vector<double> x(200000);
    for (auto& v : x) v = std::abs(BiologicalNoise::symmetricStable(alpha, 1.0, rng));
    std::sort(x.begin(), x.end(), std::greater<double>());
    const std::size_t k = 2000;  // top 1%
    double hill = 0;
    for (std::size_t i = 0; i < k; ++i) hill += std::log(x[i] / x[k]);
    const double alpha_hat = k / hill;
    EXPECT_NEAR(alpha_hat, alpha, 0.15 * alpha) << "alpha " << alpha;
  }
}

TEST(BiologicalNoise, IsSymmetric) {
  Rng rng(2);
  int positive = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) positive += BiologicalNoise::symmetricStable(1.5, 1.0, rng) > 0;
  EXPECT_NEAR(static_cast<double>(positive) / n, 0.5, 0.01);  // 4 standard errors
}

TEST(TurbulenceNoise, Ar1AutocorrelationAndVariance) {
  TurbulenceNoiseConfig c;
  c.rho = 0.8;
  c.sigma0 = 0.2;
  c.u0_mps = 0.5;
  c.alpha_u = 2.0;
  TurbulenceNoise n(c);
  EXPECT_DOUBLE_EQ(n.sigma(1.0), 0.2 * 4.0);
  n.reset(9);
  const double u = 0.5;
  std::vector<double> x(100000);
  for (int i = 0; i < 1000; ++i) n.sample(u);  // burn in
  for (auto& v : x) v = n.sample(u);
  const double var = variance(x);
  EXPECT_NEAR(var, 0.04 / (1 - 0.64), 0.05 * 0.04 / 0.36);
  for (int lag : {1, 2, 3}) {
    double acc = 0;
    for (std::size_t i = lag; i < x.size(); ++i) acc += x[i] * x[i - lag];
    const double r = acc / (x.size() - lag) / var;
    EXPECT_NEAR(r, std::pow(0.8, lag), 0.02) << "lag " << lag;
  }
}

TEST(GeologicalNoise, KasdinTapsFollowTheRecursion) {
  GeologicalNoiseConfig c;
  c.beta = 1.0;
  c.filter_length = 8;
  GeologicalNoise g(c);
  // h_k = h_{k-1} (k - 1 + beta/2) / k: 1, 1/2, 3/8, 5/16, ...
  EXPECT_DOUBLE_EQ(g.taps()[0], 1.0);
  EXPECT_DOUBLE_EQ(g.taps()[1], 0.5);
  EXPECT_DOUBLE_EQ(g.taps()[2], 0.375);
  EXPECT_DOUBLE_EQ(g.taps()[3], 0.3125);
}

TEST(GeologicalNoise, SpectralSlopeIsMinusBeta) {
  for (double beta : {0.8, 1.5}) {
    GeologicalNoiseConfig c;
    c.beta = beta;
    c.sigma = 1.0;
    c.filter_length = 4096;
    GeologicalNoise g(c);
    g.reset(17);
    // Averaged periodogram (Bartlett) over segments of 1024 samples.
    const int seg = 1024, segments = 64;
    std::vector<double> psd(seg / 2, 0.0);
    std::vector<double> x(seg);
    for (int s = 0; s < segments; ++s) {
      for (auto& v : x) v = g.sample();
      for (int f = 1; f < seg / 8; ++f) {
        std::complex<double> acc = 0;
        for (int t = 0; t < seg; ++t) acc += x[t] * std::polar(1.0, -2 * M_PI * f * t / seg);
        psd[f] += std::norm(acc);
      }
    }
    // Fit log PSD against log omega over the band where the truncated filter is exact (above
    // 2 pi / 1024 and well below Nyquist, where |2 sin(w/2)| departs from w).
    std::vector<double> lx, ly;
    for (int f = 4; f < seg / 8; ++f) {
      lx.push_back(std::log(2 * M_PI * f / seg));
      ly.push_back(std::log(psd[f]));
    }
    EXPECT_NEAR(slope(lx, ly), -beta, 0.1) << "beta " << beta;
  }
}

TEST(NoiseChannel, SeededAndIndependent) {
  NoiseConfig c;
  NoiseChannel a(c), b(c), d(c);
  a.reset(1, "x");
  b.reset(1, "x");
  d.reset(1, "y");
  for (int i = 0; i < 100; ++i) {
    const NoiseSample sa = a.sample(1.0, 0.2), sb = b.sample(1.0, 0.2), sd = d.sample(1.0, 0.2);
    EXPECT_EQ(sa.sum(), sb.sum());
    EXPECT_NE(sa.geo, sd.geo);
  }
  c.enabled = false;
  NoiseChannel off(c);
  off.reset(1, "x");
  EXPECT_EQ(off.sample(1.0, 0.2).sum(), 0.0);
}
