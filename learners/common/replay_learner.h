#pragma once
// The off-policy learners' shared base (DQN, P-DQN / MP-DQN, DDPG, SAC and DHEA-MECD): n-step
// transitions into a replay buffer (uniform unless per_alpha > 0), the act/observe/update cycle with
// its update schedule (update_schedule.h: `train_every`, `gradient_steps`), minibatches as tensors,
// priorities from TD errors, and the buffer in the checkpoint. A learner adds what it keeps of an
// action (`stored_params` numbers per transition: 4 for the hybrid c; DDPG and SAC keep their
// 9-dimensional continuous action) and, if it is recurrent, `state_dim` floats of recurrent state at
// s and at s' (R2D2's stored state, through stateBefore() and stateNow()).
//
// Thread safety: one instance per thread.

#include <memory>

#include "n_step.h"
#include "replay_buffer.h"
#include "torch_learner.h"
#include "update_schedule.h"

namespace auvlab::learning {

struct TensorBatch {
  torch::Tensor s, s2, d, a, r, discount, weights;
  std::vector<std::size_t> indices;
  std::vector<float> h, h2;  // the stored recurrent state at s and at s', [batch * state_dim] (none: 0)
};

/// What a learner's replay keeps per transition beyond (s, d, r, s', discount), and the name of its
/// sampling stream (a stream of the learner's seed).
struct ReplayStorage {
  int stored_params = 4;
  int state_dim = 0;
  std::string stream;
};

class ReplayLearner : public TorchLearner {
 public:
  /// The baselines' form: the replay's stream is `name/replay`, no recurrent state.
  ReplayLearner(const std::string& name, const ObservationLayout& layout, const ParamSet& given,
                const CommonParams& common, const ReplayParams& replay, std::vector<std::string> stat_keys,
                int stored_params);
  /// Seed, threads and discount given apart (learners with parameters of their own), and the storage.
  ReplayLearner(std::string name, const ObservationLayout& layout, const ParamSet& given, long seed,
                long threads, double gamma, const ReplayParams& replay, std::vector<std::string> stat_keys,
                const ReplayStorage& storage);

  /// The transition (training only) through the n-step accumulator into the replay.
  void observe(const Transition& t) override;
  /// The gradient steps the schedule says are due (none while evaluating).
  int update() final;

 protected:
  /// The numbers stored for an executed action (default: its c).
  virtual std::vector<double> storedAction(const HybridAction& a) const { return {a.c.begin(), a.c.end()}; }
  /// The recurrent state before the step being observed (h_{t-1}, kept at its s) and now (kept at the
  /// s' of the transitions the step completes): state_dim floats each; none by default.
  virtual std::vector<float> stateBefore() const { return {}; }
  virtual std::vector<float> stateNow() const { return {}; }
  /// One gradient update from one minibatch.
  virtual void gradientStep() = 0;
  /// A minibatch with importance-sampling exponent beta (1 unless the learner anneals it).
  TensorBatch sample(double beta = 1.0);
  /// New priorities from |TD errors| (a no-op for uniform replay).
  void reprioritize(const TensorBatch& b, const torch::Tensor& td);
  void saveExtra(const std::string& directory) const override;
  void loadExtra(const std::string& directory) override;

  const int stored_params_;
  const ReplayParams replay_params_;

 private:
  std::unique_ptr<PrioritizedReplay> replay_;
  std::unique_ptr<NStepAccumulator> n_step_;
};

}  // namespace auvlab::learning
