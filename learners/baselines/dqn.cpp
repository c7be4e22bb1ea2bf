// DQN (Mnih et al. 2015) with double-Q targets (van Hasselt et al. 2016) over a discretized hybrid
// action (hybrid_codec.h: 13 maneuver-parameter pairs), n-step returns, Huber loss, soft targets.
#include "baselines.h"
#include "hybrid_codec.h"
#include "replay_learner.h"

namespace auvlab::learning {
namespace {

struct DqnParams {
  CommonParams common;
  EpsilonSchedule epsilon;
  ReplayParams replay;
};
template <class V>
void describe(V& v, DqnParams& p) {
  describe(v, p.common);
  describe(v, p.epsilon);
  describe(v, p.replay);
}

class DqnLearner final : public ReplayLearner {
 public:
  DqnLearner(std::string alias, const ObservationLayout& layout, const ParamSet& given, const DqnParams& p)
      : ReplayLearner(std::move(alias), layout, given, p.common, p.replay, {"epsilon", "q_loss", "mean_q"},
                      1),
        params_(p) {
    const int64_t h = p.common.hidden, n = static_cast<int64_t>(discreteTable().size());
    q_ = mlp(layout.dim(), {h, h}, n);
    target_ = mlp(layout.dim(), {h, h}, n);
    opt_ = std::make_unique<torch::optim::Adam>(q_->parameters(), torch::optim::AdamOptions(p.common.lr));
    addWithTarget("q", *q_, *target_);
    addOptimizer("optimizer", *opt_);
  }

  HybridAction act(std::span<const double> observation) override {
    last_index_ = greedyIndex(observation);
    if (training_) {
      const double epsilon = params_.epsilon.at(env_steps_);
      addStat("epsilon", epsilon);
      if (rng_.uniform() < epsilon) last_index_ = static_cast<int>(rng_.below(discreteTable().size()));
    }
    return discreteTable()[static_cast<std::size_t>(last_index_)];
  }

  void gradientStep() override {
    const TensorBatch b = sample();
    const torch::Tensor index = b.a.select(1, 0).to(torch::kLong);
    torch::Tensor y;
    {
      torch::NoGradGuard guard;
      const torch::Tensor next = q_->forward(b.s2).argmax(1, true);  // double Q: online picks
      y = b.r + b.discount * target_->forward(b.s2).gather(1, next).squeeze(1);
    }
    const torch::Tensor q = q_->forward(b.s).gather(1, index.unsqueeze(1)).squeeze(1);
    const torch::Tensor loss = (b.weights * torch::smooth_l1_loss(q, y, at::Reduction::None)).mean();
    opt_->zero_grad();
    loss.backward();
    clipGradients(*q_, params_.common.grad_clip);
    opt_->step();
    softUpdate(*target_, *q_, params_.replay.tau);
    reprioritize(b, y - q);
    recordLoss("q_loss", loss.item<double>());
    addStat("mean_q", q.mean().item<double>());
  }

 private:
  std::vector<double> storedAction(const HybridAction&) const override { return {double(last_index_)}; }
  int greedyIndex(std::span<const double> obs) {
    c10::InferenceMode guard;
    return static_cast<int>(q_->forward(observationTensor(obs)).argmax(1).item<int64_t>());
  }

  const DqnParams params_;
  torch::nn::Sequential q_{nullptr}, target_{nullptr};
  std::unique_ptr<torch::optim::Adam> opt_;
  int last_index_ = 0;
};

}  // namespace

// Searched by `auvlab tune` (docs/tuning.md): the step size, the discount, the exploration schedule and
// the replay's batch and n.
std::vector<ParamDecl> dqnParams() {
  return withSearch(declareParams(DqnParams{}), {{"lr", ParamSearch::range(1e-4, 3e-3, true)},
                                                 {"gamma", ParamSearch::range(0.9, 0.995)},
                                                 {"epsilon_decay", ParamSearch::range(5e-5, 1e-3, true)},
                                                 {"batch_size", ParamSearch::range(32, 256, true)},
                                                 {"n_step", ParamSearch::range(1, 5)}});
}
std::unique_ptr<TorchLearner> makeDqn(std::string alias, const ObservationLayout& layout, const ParamSet& p) {
  return std::make_unique<DqnLearner>(std::move(alias), layout, p, readParams<DqnParams>(p));
}

}  // namespace auvlab::learning
