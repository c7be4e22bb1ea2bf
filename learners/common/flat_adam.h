#pragma once
// Adam (Kingma and Ba 2015, "Adam: A Method for Stochastic Optimization", ICLR) on the one flat tensor
// of a FlatParameters, in one pass over memory: the gradient-norm clipping factor, both moment
// updates, the parameter step and, optionally, the soft target update tau (p - target) of the same
// parameters. torch::optim::Adam plus clip_grad_norm_ plus lerp_ made about eleven passes over the
// DHEA-MECD critic's parameters per update (measured: 0.6 ms of a 9 ms update).
//
// The same update as torch::optim::Adam without weight decay or AMSGrad:
//   m <- beta1 m + (1 - beta1) g,  v <- beta2 v + (1 - beta2) g^2,
//   p <- p - lr / (1 - beta1^t) * m / (sqrt(v) / sqrt(1 - beta2^t) + eps);
// tests compare it with torch::optim::Adam. Thread safety: one thread at a time.

#include <torch/torch.h>

#include <string>

#include "flat_parameters.h"

namespace auvlab::learning {

class FlatAdam {
 public:
  FlatAdam(FlatParameters& params, double lr, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-8);

  /// One step on the gradient scaled by `grad_scale`; with `target` (same layout), then also
  /// target <- target + tau (p - target) with the stepped p.
  void step(double grad_scale = 1.0, FlatParameters* target = nullptr, double tau = 0.0);

  /// Elements [0, count) of the flat tensor (the first parameters it was built from) step with `lr`
  /// instead: a parameter group of torch's Adam with its own learning rate. 0 freezes them.
  void setLeadingLearningRate(int64_t count, double lr);

  /// The factor clip_grad_norm_ applies: max_norm / (||grad|| + 1e-6) when that is below 1, else 1.
  static double clipScale(const torch::Tensor& grad, double max_norm);

  long steps() const { return step_; }
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  FlatParameters& params_;
  double lr_, beta1_, beta2_, eps_;
  int64_t leading_count_ = 0;
  double leading_lr_ = 0;
  torch::Tensor exp_avg_, exp_avg_sq_;
  long step_ = 0;
};

}  // namespace auvlab::learning
