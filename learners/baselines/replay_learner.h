#pragma once
// The off-policy half of the baselines (DQN, P-DQN / MP-DQN, DDPG, SAC): n-step transitions into a
// replay buffer (uniform unless per_alpha > 0), warm-up, minibatches as tensors, and the buffer in the
// checkpoint, and the update schedule (update_schedule.h: `train_every`, `gradient_steps`).
// `stored_params` is how many action numbers a learner keeps per transition (4 for the hybrid c; DDPG
// and SAC keep their 9-dimensional continuous action).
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
};

class ReplayLearner : public TorchLearner {
 public:
  ReplayLearner(std::string name, const ObservationLayout& layout, const ParamSet& given,
                const CommonParams& common, const ReplayParams& replay, std::vector<std::string> stat_keys,
                int stored_params);

  void observe(const Transition& t) override;
  /// The gradient steps the schedule says are due (none while evaluating).
  int update() final;

 protected:
  /// The numbers stored for an executed action (default: its c).
  virtual std::vector<double> storedAction(const HybridAction& a) const { return {a.c.begin(), a.c.end()}; }
  /// One gradient update from one minibatch.
  virtual void gradientStep() = 0;
  TensorBatch sample();
  /// New priorities from |TD errors| (a no-op for uniform replay).
  void reprioritize(const TensorBatch& b, const torch::Tensor& td);
  void saveExtra(const std::string& directory) const override;
  void loadExtra(const std::string& directory) override;

  const int stored_params_;
  const ReplayParams replay_params_;

 private:
  std::unique_ptr<PrioritizedReplay> replay_;
  std::unique_ptr<NStepAccumulator> n_step_;
  std::vector<double> stored_;  // the stored action of the step being observed
};

}  // namespace auvlab::learning
