// The sum tree behind prioritized replay: sums, proportional sampling (chi-square), updates.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "auvlab/common/rng.h"
#include "sum_tree.h"

using auvlab::Rng;
using auvlab::learning::SumTree;

TEST(SumTree, TotalsFollowEveryUpdate) {
  SumTree t(10);
  EXPECT_EQ(t.total(), 0.0);
  for (std::size_t i = 0; i < 10; ++i) t.set(i, static_cast<double>(i + 1));
  EXPECT_DOUBLE_EQ(t.total(), 55.0);
  t.set(3, 0.5);
  EXPECT_DOUBLE_EQ(t.total(), 55.0 - 4.0 + 0.5);
  EXPECT_DOUBLE_EQ(t.priority(3), 0.5);
  EXPECT_DOUBLE_EQ(t.maxPriority(), 10.0);
  EXPECT_THROW(t.set(10, 1.0), std::out_of_range);
  EXPECT_THROW(t.set(0, -1.0), std::invalid_argument);
}

TEST(SumTree, FindWalksThePrefixSums) {
  SumTree t(4);
  t.set(0, 1.0);
  t.set(1, 0.0);
  t.set(2, 2.0);
  t.set(3, 3.0);
  EXPECT_EQ(t.find(0.0), 0u);
  EXPECT_EQ(t.find(0.999), 0u);
  EXPECT_EQ(t.find(1.0), 2u);  // leaf 1 has no mass
  EXPECT_EQ(t.find(2.999), 2u);
  EXPECT_EQ(t.find(3.0), 3u);
  EXPECT_EQ(t.find(5.999), 3u);
}

TEST(SumTree, SamplingIsProportionalByChiSquare) {
  const std::size_t n = 20;
  SumTree t(n);
  std::vector<double> p(n);
  Rng rng(7);
  for (std::size_t i = 0; i < n; ++i) t.set(i, p[i] = 0.1 + rng.uniform() * 2.0);
  const double total = std::accumulate(p.begin(), p.end(), 0.0);
  std::vector<double> counts(n, 0.0);
  const int draws = 200000;
  for (int k = 0; k < draws; ++k) counts[t.find(rng.uniform() * t.total())] += 1;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double expected = draws * p[i] / total;
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  // 19 degrees of freedom: P(chi2 > 43.8) = 0.001.
  EXPECT_LT(chi2, 43.8);
}

TEST(SumTree, ManyUpdatesDoNotDrift) {
  SumTree t(1000);
  Rng rng(3);
  std::vector<double> p(1000, 0.0);
  for (int k = 0; k < 200000; ++k) {
    const std::size_t i = rng.below(1000);
    p[i] = rng.uniform() * 5;
    t.set(i, p[i]);
  }
  EXPECT_NEAR(t.total(), std::accumulate(p.begin(), p.end(), 0.0), 1e-9);
}
