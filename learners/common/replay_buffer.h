#pragma once
// Prioritized experience replay (Schaul et al. 2016, proportional variant) for hybrid actions:
// transitions (s, d, c, r, s', discount) in flat float arrays (discount: what multiplies the
// bootstrap value of s' in the TD target; 0 for a terminal s', gamma^n for an n-step transition), a sum tree
// over priorities^alpha, stratified sampling, importance-sampling weights (N P(i))^-beta / max, beta annealed
// to 1, and new transitions at the largest priority seen. The sampling generator is part of the saved state.
// A recurrent learner may keep `state_dim` floats of recurrent state per transition, at s and at s'
// (R2D2's "stored state", Kapturowski et al. 2019); with state_dim 0 nothing is kept or saved.
// Each transition carries a flag: its action was the fallback supervisor's, executed in place of the
// learner's own (training through the shield stores what happened, and says so).
//
// Thread safety: one thread at a time.

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "auvlab/common/rng.h"
#include "sum_tree.h"

namespace auvlab::learning {

struct ReplayBatch {
  std::vector<std::size_t> indices;
  std::vector<float> obs, next_obs, action_params, reward, discount, weights;
  std::vector<float> state, next_state;  // [batch * state_dim] each, when the replay keeps state
  std::vector<int64_t> discrete;
  std::vector<std::uint8_t> overridden;  // 1: the supervisor chose the stored action
};

class PrioritizedReplay {
 public:
  PrioritizedReplay(std::size_t capacity, int obs_dim, int action_params, double alpha, std::uint64_t seed,
                    int state_dim = 0);

  /// state, next_state: state_dim floats each (the recurrent state at s and at s'), or null when
  /// state_dim is 0. overridden: the action (d, c) was the supervisor's, not the learner's.
  void add(const std::vector<double>& obs, int d, const double* c, double reward,
           const std::vector<double>& next_obs, double discount, const float* state = nullptr,
           const float* next_state = nullptr, bool overridden = false);
  /// A stratified prioritized batch with IS weights for exponent beta.
  ReplayBatch sample(std::size_t batch, double beta);
  /// New priorities from absolute TD errors: (|delta| + eps)^alpha.
  void updatePriorities(const std::vector<std::size_t>& indices, const std::vector<float>& td_errors);

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  int stateDim() const { return state_dim_; }
  const SumTree& tree() const { return tree_; }

  /// The transitions held (not the whole capacity), priorities and the generator, under a versioned
  /// header; load() also reads the version 1 and 2 files of earlier auvlab versions (no flags: none
  /// overridden).
  void save(const std::string& file) const;
  void load(const std::string& file);

 private:
  /// The stored columns in file order with their width per transition: one list for save and load
  /// (the override flags from version 3 on).
  template <class Self, class F>
  static void forEachColumn(Self& self, std::uint64_t version, F&& f) {
    const auto od = static_cast<std::size_t>(self.obs_dim_), pd = static_cast<std::size_t>(self.params_),
               sd = static_cast<std::size_t>(self.state_dim_);
    f(self.obs_, od);
    f(self.next_obs_, od);
    f(self.params_data_, pd);
    f(self.reward_, 1);
    f(self.discount_, 1);
    f(self.discrete_, 1);
    f(self.state_, sd);
    f(self.next_state_, sd);
    if (version >= 3) f(self.overridden_, 1);
  }
  void writeTail(std::ofstream& out) const;
  void readTail(std::ifstream& in, const std::string& file);
  void loadVersion1(std::ifstream& in, const std::string& file);
  std::size_t capacity_;
  int obs_dim_, params_, state_dim_;
  double alpha_;
  std::size_t next_ = 0, size_ = 0;
  std::vector<float> obs_, next_obs_, params_data_, reward_, discount_, state_, next_state_;
  std::vector<int64_t> discrete_;
  std::vector<std::uint8_t> overridden_;
  SumTree tree_;
  Rng rng_;
};

}  // namespace auvlab::learning
