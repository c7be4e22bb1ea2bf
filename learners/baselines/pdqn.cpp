// P-DQN (Xiong et al. 2018, "Parametrized Deep Q-Networks Learning: RL with Discrete-Continuous
// Hybrid Action Space"): a parameter network x(s) gives every maneuver's parameter, a Q network
// Q(s, x) gives a value per maneuver, d = argmax_d Q(s, x(s))_d. The parameter network maximizes
// sum_d Q(s, d, x(s)); bounded parameters use inverting gradients (Hausknecht and Stone 2016), as in
// the reference code (cycraig/MP-DQN). MP-DQN (Bester et al. 2019; alias `mpdqn`) feeds Q one pass
// per maneuver with only that maneuver's parameter, removing P-DQN's false gradients.
#include "baselines.h"
#include "exploration.h"
#include "hybrid_codec.h"
#include "replay_learner.h"

namespace auvlab::learning {
namespace {

struct PdqnParams {
  CommonParams common;
  EpsilonSchedule epsilon;
  ReplayParams replay;
  double lr_actor = 1e-4;
  double tau_actor = 0.001;
  double action_noise = 0.2;
};
template <class V>
void describe(V& v, PdqnParams& p) {
  describe(v, p.common);
  describe(v, p.epsilon);
  describe(v, p.replay);
  v.field("lr_actor", p.lr_actor, {.min = 1e-7, .max = 1.0, .doc = "parameter network learning rate"});
  v.field("tau_actor", p.tau_actor, {.min = 0.0, .max = 1.0, .doc = "parameter network soft target rate"});
  v.field("action_noise", p.action_noise,
          {.min = 0.0, .max = 2.0, .doc = "Gaussian noise on the parameters (greedy steps)"});
}

class PdqnLearner final : public ReplayLearner {
 public:
  PdqnLearner(std::string alias, const ObservationLayout& layout, const ParamSet& given, const PdqnParams& p,
              bool multipass)
      : ReplayLearner(std::move(alias), layout, given, p.common, p.replay,
                      {"epsilon", "q_loss", "actor_loss", "mean_q"}, kActionParams),
        params_(p),
        multipass_(multipass) {
    const int64_t h = p.common.hidden, in = layout.dim() + kActionParams;
    q_ = mlp(in, {h, h}, kManeuvers);
    q_target_ = mlp(in, {h, h}, kManeuvers);
    x_ = mlp(layout.dim(), {h, h}, kActionParams);
    x_target_ = mlp(layout.dim(), {h, h}, kActionParams);
    q_opt_ = std::make_unique<torch::optim::Adam>(q_->parameters(), torch::optim::AdamOptions(p.common.lr));
    x_opt_ = std::make_unique<torch::optim::Adam>(x_->parameters(), torch::optim::AdamOptions(p.lr_actor));
    addWithTarget("q", *q_, *q_target_);
    addWithTarget("x", *x_, *x_target_);
    addOptimizer("q_optimizer", *q_opt_);
    addOptimizer("x_optimizer", *x_opt_);
  }

  HybridAction act(std::span<const double> observation) override {
    HybridAction a;
    {
      c10::InferenceMode guard;
      const torch::Tensor s = observationTensor(observation);
      const torch::Tensor x = x_->forward(s).clamp(-1.0, 1.0);
      a.d = static_cast<int>(allQ(*q_, s, x).argmax(1).item<int64_t>());
      for (int k = 0; k < kActionParams; ++k) a.c[static_cast<std::size_t>(k)] = x[0][k].item<double>();
    }
    if (!training_) return a;
    const double epsilon = params_.epsilon.at(env_steps_);
    addStat("epsilon", epsilon);
    return explore(a, rng_, epsilon, params_.action_noise);
  }

  void gradientStep() override {
    const TensorBatch b = sample();
    torch::Tensor y;
    {
      torch::NoGradGuard guard;
      const torch::Tensor q2 = allQ(*q_target_, b.s2, x_target_->forward(b.s2).clamp(-1.0, 1.0));
      y = b.r + b.discount * std::get<0>(q2.max(1));
    }
    const torch::Tensor c = multipass_ ? maskParameters(b.a, b.d) : b.a;
    const torch::Tensor q = q_->forward(torch::cat({b.s, c}, 1)).gather(1, b.d.unsqueeze(1)).squeeze(1);
    const torch::Tensor q_loss = (b.weights * (y - q).pow(2)).mean();
    q_opt_->zero_grad();
    q_loss.backward();
    clipGradients(*q_, params_.common.grad_clip);
    q_opt_->step();

    // Parameter network: inverting gradients of sum_d Q(s, d, x(s)) with respect to x.
    const torch::Tensor x = x_->forward(b.s);
    const torch::Tensor x_leaf = x.detach().requires_grad_(true);
    const torch::Tensor objective = allQ(*q_, b.s, x_leaf).sum(1).mean();
    const torch::Tensor dq_dx = torch::autograd::grad({objective}, {x_leaf})[0];
    x_opt_->zero_grad();
    x.backward(invertedGradient(dq_dx, x));
    clipGradients(*x_, params_.common.grad_clip);
    x_opt_->step();
    softUpdate(*q_target_, *q_, params_.replay.tau);
    softUpdate(*x_target_, *x_, params_.tau_actor);
    reprioritize(b, y - q);

    recordLoss("q_loss", q_loss.item<double>());
    recordLoss("actor_loss", -objective.item<double>());
    addStat("mean_q", q.mean().item<double>());
  }

 private:
  /// Q(s, d, x) for every d: [B, |D|]. P-DQN: one pass with all of x; MP-DQN: pass d sees x_d only.
  torch::Tensor allQ(torch::nn::SequentialImpl& q, const torch::Tensor& s, const torch::Tensor& x) const {
    if (!multipass_) return q.forward(torch::cat({s, x}, 1));
    const int64_t B = s.size(0);
    const torch::Tensor d = torch::arange(kManeuvers, torch::kLong).repeat_interleave(B);
    const torch::Tensor out =
        q.forward(torch::cat({s.repeat({kManeuvers, 1}), maskParameters(x.repeat({kManeuvers, 1}), d)}, 1));
    return out.view({kManeuvers, B, kManeuvers}).diagonal(0, 0, 2);
  }

  const PdqnParams params_;
  const bool multipass_;
  torch::nn::Sequential q_{nullptr}, q_target_{nullptr}, x_{nullptr}, x_target_{nullptr};
  std::unique_ptr<torch::optim::Adam> q_opt_, x_opt_;
};

}  // namespace

// Searched by `auvlab tune` (docs/tuning.md), for pdqn and mpdqn alike: both step sizes, the discount,
// the exploration schedule and the replay's batch and n.
std::vector<ParamDecl> pdqnParams() {
  return withSearch(declareParams(PdqnParams{}), {{"lr", ParamSearch::range(1e-4, 3e-3, true)},
                                                  {"lr_actor", ParamSearch::range(1e-5, 1e-3, true)},
                                                  {"gamma", ParamSearch::range(0.9, 0.995)},
                                                  {"epsilon_decay", ParamSearch::range(5e-5, 1e-3, true)},
                                                  {"batch_size", ParamSearch::range(32, 256, true)},
                                                  {"n_step", ParamSearch::range(1, 5)}});
}
std::unique_ptr<TorchLearner> makePdqn(std::string alias, const ObservationLayout& layout,
                                       const ParamSet& p) {
  return std::make_unique<PdqnLearner>(std::move(alias), layout, p, readParams<PdqnParams>(p), false);
}
std::unique_ptr<TorchLearner> makeMpdqn(std::string alias, const ObservationLayout& layout,
                                        const ParamSet& p) {
  return std::make_unique<PdqnLearner>(std::move(alias), layout, p, readParams<PdqnParams>(p), true);
}

}  // namespace auvlab::learning
