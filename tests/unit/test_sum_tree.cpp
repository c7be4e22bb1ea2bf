// The sum tree behind prioritized replay: sums, proportional sampling (chi-square), updates; the
// replay's priority updates and importance-sampling weights, its files, and the supervisor's flags
// through the n-step accumulator into the replay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>

#include "auvlab/common/rng.h"
#include "n_step.h"
#include "replay_buffer.h"
#include "sum_tree.h"
#include "test_support.h"

using auvlab::Rng;
using auvlab::learning::PrioritizedReplay;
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

TEST(PrioritizedReplay, PrioritiesFollowTdErrorsAndWeightsAreNormalizedImportanceRatios) {
  const double alpha = 0.6;
  PrioritizedReplay replay(8, 2, 4, alpha, 7);
  const double c[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    const std::vector<double> s = {static_cast<double>(i), 0.0};
    replay.add(s, i % 5, c, /*reward=*/i, s, 0.9);
  }
  const std::vector<float> td = {0.5f, -2.0f, 0.1f, 1.0f};
  replay.updatePriorities({0, 1, 2, 3}, td);
  for (std::size_t i = 0; i < 4; ++i)  // (|delta| + eps)^alpha (Eq. 31)
    EXPECT_NEAR(replay.tree().priority(i), std::pow(std::abs(td[i]) + 1e-6, alpha), 1e-9) << i;

  for (const double beta : {0.0, 0.4, 1.0}) {
    const auto b = replay.sample(64, beta);
    // w_j = (N P(i_j))^-beta / max_k (N P(i_k))^-beta over the batch.
    std::vector<double> raw;
    for (const std::size_t i : b.indices)
      raw.push_back(std::pow(4.0 * replay.tree().priority(i) / replay.tree().total(), -beta));
    const double max_raw = *std::max_element(raw.begin(), raw.end());
    float max_w = 0;
    for (std::size_t j = 0; j < b.indices.size(); ++j) {
      EXPECT_NEAR(b.weights[j], raw[j] / max_raw, 1e-6) << "beta " << beta;
      EXPECT_EQ(b.reward[j], static_cast<float>(b.indices[j]));  // the row is the sampled transition
      max_w = std::max(max_w, b.weights[j]);
    }
    EXPECT_FLOAT_EQ(max_w, 1.0f);
    // The least likely transition (index 2) is sampled (stratified) and, for beta > 0, weighs most.
    const auto at2 = std::find(b.indices.begin(), b.indices.end(), std::size_t{2});
    ASSERT_NE(at2, b.indices.end());
    EXPECT_FLOAT_EQ(b.weights[static_cast<std::size_t>(at2 - b.indices.begin())], 1.0f);
    if (beta == 0.0) {
      for (const float w : b.weights) EXPECT_FLOAT_EQ(w, 1.0f);
    }
  }
}

TEST(PrioritizedReplay, SavesOnlyWhatItHoldsAndResumesSamplingBitForBit) {
  // A buffer of capacity 10,000 holding 300 transitions with 6 floats of recurrent state each: the
  // file holds the 300 (plus the sum tree), and a loaded copy samples exactly what the original does.
  const int obs_dim = 5, params = 4, state_dim = 6;
  PrioritizedReplay a(10000, obs_dim, params, 0.6, 7, state_dim);
  Rng rng(8);
  std::vector<double> s(obs_dim), s2(obs_dim);
  std::vector<float> h(state_dim), h2(state_dim);
  double c[4];
  for (int i = 0; i < 300; ++i) {
    for (auto& v : s) v = rng.uniform();
    for (auto& v : s2) v = rng.uniform();
    for (auto& v : h) v = static_cast<float>(rng.normal());
    for (auto& v : h2) v = static_cast<float>(rng.normal());
    for (double& v : c) v = rng.uniform(-1, 1);
    a.add(s, static_cast<int>(rng.below(5)), c, rng.normal(), s2, 0.95, h.data(), h2.data(), i % 7 == 0);
  }
  a.updatePriorities({3, 4, 5}, {2.0f, 0.1f, 7.0f});
  const auto file = auvlab::test::tempDir("replay") / "replay.bin";
  a.save(file.string());
  const auto per_row = (2 * obs_dim + params + 3 + 2 * state_dim) * sizeof(float) + 1;  // + the flag
  const auto tree_bytes = a.tree().nodes().size() * sizeof(double);
  EXPECT_LT(std::filesystem::file_size(file), 300 * per_row + tree_bytes + 4096);
  PrioritizedReplay b(10000, obs_dim, params, 0.6, 99, state_dim);
  b.load(file.string());
  EXPECT_EQ(b.size(), 300u);
  const auvlab::learning::ReplayBatch x = a.sample(32, 0.5), y = b.sample(32, 0.5);
  EXPECT_EQ(x.indices, y.indices);
  EXPECT_EQ(x.obs, y.obs);
  EXPECT_EQ(x.state, y.state);
  EXPECT_EQ(x.next_state, y.next_state);
  EXPECT_EQ(x.weights, y.weights);
  EXPECT_EQ(x.overridden, y.overridden);
  for (std::size_t j = 0; j < x.indices.size(); ++j)
    EXPECT_EQ(x.overridden[j], x.indices[j] % 7 == 0 ? 1 : 0);
  // Another shape is refused before anything changes.
  PrioritizedReplay other(10000, obs_dim, params, 0.6, 1, 0);
  EXPECT_THROW(other.load(file.string()), std::runtime_error);
  EXPECT_EQ(other.size(), 0u);
}

TEST(PrioritizedReplay, AVersionTwoFileWithoutFlagsStillLoads) {
  // Checkpoints written before the override flags (replay version 2) load, with no transition
  // flagged: the same file with the flag column cut out and the version set back to 2.
  const int obs_dim = 3, params = 4;
  PrioritizedReplay a(100, obs_dim, params, 0.0, 5);
  std::vector<double> s(obs_dim, 0.5);
  const double c[4] = {0.1, 0.2, 0.3, 0.4};
  for (int i = 0; i < 20; ++i) a.add(s, i % 5, c, i, s, 0.9, nullptr, nullptr, true);
  const auto dir = auvlab::test::tempDir("replay-v2");
  a.save((dir / "v3.bin").string());
  std::ifstream in(dir / "v3.bin", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // magic + 7 header words, then per column a length word and its rows: obs, next_obs, params,
  // reward, discount (float), discrete (int64), state, next_state (empty here), then the flags.
  std::size_t at = 8 + 7 * 8;
  for (const std::size_t column_bytes :
       {20u * obs_dim * 4, 20u * obs_dim * 4, 20u * params * 4, 20u * 4, 20u * 4, 20u * 8, 0u, 0u})
    at += 8 + column_bytes;
  std::vector<char> v2(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(at));
  v2.insert(v2.end(), bytes.begin() + static_cast<std::ptrdiff_t>(at + 8 + 20), bytes.end());
  const std::uint64_t version = 2;
  std::copy_n(reinterpret_cast<const char*>(&version), 8, v2.begin() + 8);
  std::ofstream((dir / "v2.bin").string(), std::ios::binary)
      .write(v2.data(), static_cast<std::streamsize>(v2.size()));
  PrioritizedReplay b(100, obs_dim, params, 0.0, 6);
  b.load((dir / "v2.bin").string());
  ASSERT_EQ(b.size(), 20u);
  const auvlab::learning::ReplayBatch x = a.sample(8, 0.0), y = b.sample(8, 0.0);
  EXPECT_EQ(x.indices, y.indices);
  EXPECT_EQ(x.reward, y.reward);
  for (std::size_t j = 0; j < 8; ++j) {
    EXPECT_EQ(x.overridden[j], 1);
    EXPECT_EQ(y.overridden[j], 0);
  }
}

TEST(NStepAccumulator, ATransitionCarriesTheFlagOfTheStepWhoseActionItStores) {
  // Steps 0..4 of an episode, steps 1 and 3 executed by the supervisor; n = 3: the transition emitted
  // for step t stores a_t, so it carries step t's flag, through the end-of-episode flush too.
  auvlab::learning::NStepAccumulator acc(3, 0.9);
  std::vector<double> obs(2, 0.0), next(2, 1.0);
  std::vector<bool> emitted;
  for (int t = 0; t < 5; ++t) {
    auvlab::Transition tr;
    tr.observation = &obs;
    tr.next_observation = &next;
    tr.reward = 1.0;
    tr.terminal = t == 4;
    tr.overridden = t == 1 || t == 3;
    acc.push(tr, {},
             [&](const auto&, const auto&, const auto&, double, const auto&, double, bool overridden) {
               emitted.push_back(overridden);
             });
  }
  EXPECT_EQ(emitted, (std::vector<bool>{false, true, false, true, false}));
}
