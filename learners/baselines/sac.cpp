// SAC (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and Applications": twin critics, target
// critics, the entropy temperature learned towards a target entropy of -dim(a)) on the continuous
// relaxation of the hybrid action (hybrid_codec.h): a tanh-squashed Gaussian over [-1, 1]^9,
// d = argmax of the first five entries, c the last four. Greedy evaluation uses the mean.
#include "baselines.h"
#include "hybrid_codec.h"
#include "replay_learner.h"

namespace auvlab::learning {
namespace {

struct SacParams {
  CommonParams common{.lr = 3e-4};
  ReplayParams replay;
};
template <class V>
void describe(V& v, SacParams& p) {
  describe(v, p.common);
  describe(v, p.replay);
}

class SacLearner final : public ReplayLearner {
 public:
  SacLearner(std::string alias, const ObservationLayout& layout, const ParamSet& given, const SacParams& p)
      : ReplayLearner(std::move(alias), layout, given, p.common, p.replay,
                      {"q_loss", "actor_loss", "alpha", "entropy"}, kContinuousDim),
        params_(p) {
    const int64_t h = p.common.hidden, in_q = layout.dim() + kContinuousDim;
    policy_ = mlp(layout.dim(), {h, h}, 2 * kContinuousDim);
    for (auto* q : {&q1_, &q2_, &q1_target_, &q2_target_}) *q = mlp(in_q, {h, h}, 1);
    log_alpha_ = torch::zeros({1}, torch::requires_grad());
    temperature_ = std::make_shared<torch::nn::Module>();
    log_alpha_ = temperature_->register_parameter("log_alpha", log_alpha_);
    std::vector<torch::Tensor> q_params = q1_->parameters();
    for (const auto& t : q2_->parameters()) q_params.push_back(t);
    const auto lr = torch::optim::AdamOptions(p.common.lr);
    policy_opt_ = std::make_unique<torch::optim::Adam>(policy_->parameters(), lr);
    q_opt_ = std::make_unique<torch::optim::Adam>(q_params, lr);
    alpha_opt_ = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_}, lr);
    addModule("policy", *policy_);
    addWithTarget("q1", *q1_, *q1_target_);
    addWithTarget("q2", *q2_, *q2_target_);
    addModule("temperature", *temperature_);
    addOptimizer("policy_optimizer", *policy_opt_);
    addOptimizer("q_optimizer", *q_opt_);
    addOptimizer("alpha_optimizer", *alpha_opt_);
  }

  HybridAction act(std::span<const double> observation) override {
    c10::InferenceMode guard;
    const torch::Tensor s = observationTensor(observation);
    torch::Tensor a;
    if (!training_) {
      a = torch::tanh(policy_->forward(s).narrow(1, 0, kContinuousDim));
    } else if (env_steps_ < params_.replay.schedule.warmup_steps) {
      a = torch::empty({1, kContinuousDim});
      for (int i = 0; i < kContinuousDim; ++i) a[0][i] = rng_.uniform(-1.0, 1.0);
    } else {
      a = std::get<0>(sampleAction(s));
    }
    last_ = a.reshape({kContinuousDim}).clone();
    return fromContinuous(last_);
  }

  void gradientStep() override {
    const TensorBatch b = sample();
    const torch::Tensor alpha = log_alpha_.exp().detach();
    torch::Tensor y;
    {
      torch::NoGradGuard guard;
      auto [a2, logp2] = sampleAction(b.s2);
      const torch::Tensor sa2 = torch::cat({b.s2, a2}, 1);
      const torch::Tensor q_next = torch::min(q1_target_->forward(sa2), q2_target_->forward(sa2)).squeeze(1);
      y = b.r + b.discount * (q_next - alpha * logp2);
    }
    const torch::Tensor sa = torch::cat({b.s, b.a}, 1);
    const torch::Tensor q1 = q1_->forward(sa).squeeze(1), q2 = q2_->forward(sa).squeeze(1);
    const torch::Tensor q_loss = (b.weights * ((y - q1).pow(2) + (y - q2).pow(2))).mean();
    q_opt_->zero_grad();
    q_loss.backward();
    q_opt_->step();

    auto [a, logp] = sampleAction(b.s);
    const torch::Tensor sa_pi = torch::cat({b.s, a}, 1);
    const torch::Tensor q_pi = torch::min(q1_->forward(sa_pi), q2_->forward(sa_pi)).squeeze(1);
    const torch::Tensor actor_loss = (alpha * logp - q_pi).mean();
    policy_opt_->zero_grad();
    actor_loss.backward();
    policy_opt_->step();
    const torch::Tensor alpha_loss = -(log_alpha_ * (logp.detach() - double(kContinuousDim))).mean();
    alpha_opt_->zero_grad();
    alpha_loss.backward();
    alpha_opt_->step();
    softUpdate(*q1_target_, *q1_, params_.replay.tau);
    softUpdate(*q2_target_, *q2_, params_.replay.tau);
    reprioritize(b, y - q1);
    recordLoss("q_loss", q_loss.item<double>());
    recordLoss("actor_loss", actor_loss.item<double>());
    addStat("alpha", alpha.item<double>());
    addStat("entropy", -logp.mean().item<double>());
  }

 private:
  /// A reparameterized tanh-Gaussian sample and its log-density (with the tanh correction).
  std::pair<torch::Tensor, torch::Tensor> sampleAction(const torch::Tensor& s) {
    const torch::Tensor out = policy_->forward(s);
    const torch::Tensor mean = out.narrow(1, 0, kContinuousDim);
    const torch::Tensor log_std = out.narrow(1, kContinuousDim, kContinuousDim).clamp(-5.0, 2.0);
    const torch::Tensor eps = at::randn(mean.sizes(), generator_, mean.options());
    const torch::Tensor u = mean + log_std.exp() * eps;
    const torch::Tensor a = torch::tanh(u);
    const torch::Tensor logp = (-0.5 * eps.pow(2) - log_std - 0.5 * std::log(2 * M_PI)).sum(1) -
                               torch::log(1 - a.pow(2) + 1e-6).sum(1);
    return {a, logp};
  }
  std::vector<double> storedAction(const HybridAction&) const override {
    return {last_.data_ptr<float>(), last_.data_ptr<float>() + kContinuousDim};
  }

  const SacParams params_;
  torch::nn::Sequential policy_{nullptr}, q1_{nullptr}, q2_{nullptr}, q1_target_{nullptr},
      q2_target_{nullptr};
  std::shared_ptr<torch::nn::Module> temperature_;
  torch::Tensor log_alpha_;
  std::unique_ptr<torch::optim::Adam> policy_opt_, q_opt_, alpha_opt_;
  torch::Tensor last_ = torch::zeros({kContinuousDim});
};

}  // namespace

// Searched by `auvlab tune` (docs/tuning.md): the step size, the discount, the target rate and the
// replay's batch and n. The entropy temperature is learned (towards -dim(a)), so no coefficient is searched.
std::vector<ParamDecl> sacParams() {
  return withSearch(declareParams(SacParams{}), {{"lr", ParamSearch::range(3e-5, 3e-3, true)},
                                                 {"gamma", ParamSearch::range(0.9, 0.995)},
                                                 {"tau", ParamSearch::range(1e-3, 0.02, true)},
                                                 {"batch_size", ParamSearch::range(32, 256, true)},
                                                 {"n_step", ParamSearch::range(1, 5)}});
}
std::unique_ptr<TorchLearner> makeSac(std::string alias, const ObservationLayout& layout, const ParamSet& p) {
  return std::make_unique<SacLearner>(std::move(alias), layout, p, readParams<SacParams>(p));
}

}  // namespace auvlab::learning
