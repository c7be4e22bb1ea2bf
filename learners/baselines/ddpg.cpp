// DDPG (Lillicrap et al. 2016) on the continuous relaxation of the hybrid action, as Hausknecht and
// Stone 2016 ("Deep reinforcement learning in parameterized action space") ran it (hybrid_codec.h):
// the actor outputs a in [-1, 1]^9, d = argmax of the first five, c the last four; the critic is
// Q(s, a). The bound is kept by their inverting gradients (default; `actor_output: tanh` squashes
// instead: with tanh the actor saturated at +-1 and learned nothing, 6% success after 200 episodes).
// Gaussian exploration noise on a, n-step targets, soft targets.
#include "baselines.h"
#include "hybrid_codec.h"
#include "replay_learner.h"

namespace auvlab::learning {
namespace {

enum class ActorOutput { Tanh, InvertingGradients };

struct DdpgParams {
  CommonParams common;
  ReplayParams replay;
  double lr_actor = 1e-4;
  double action_noise = 0.3;
  ActorOutput actor_output = ActorOutput::InvertingGradients;
};
template <class V>
void describe(V& v, DdpgParams& p) {
  describe(v, p.common);
  describe(v, p.replay);
  v.field("lr_actor", p.lr_actor, {.min = 1e-7, .max = 1.0, .doc = "actor learning rate"});
  v.field("action_noise", p.action_noise, {.min = 0.0, .max = 2.0, .doc = "std of the Gaussian noise on a"});
  enumField(v, "actor_output", p.actor_output,
            {{"tanh", ActorOutput::Tanh}, {"inverting_gradients", ActorOutput::InvertingGradients}},
            {.doc = "bound a by tanh or by inverting gradients (Hausknecht and Stone 2016)"});
}

class DdpgLearner final : public ReplayLearner {
 public:
  DdpgLearner(std::string alias, const ObservationLayout& layout, const ParamSet& given, const DdpgParams& p)
      : ReplayLearner(std::move(alias), layout, given, p.common, p.replay, {"q_loss", "actor_loss", "mean_q"},
                      kContinuousDim),
        params_(p) {
    const int64_t h = p.common.hidden;
    actor_ = mlp(layout.dim(), {h, h}, kContinuousDim);
    actor_target_ = mlp(layout.dim(), {h, h}, kContinuousDim);
    critic_ = mlp(layout.dim() + kContinuousDim, {h, h}, 1);
    critic_target_ = mlp(layout.dim() + kContinuousDim, {h, h}, 1);
    actor_opt_ =
        std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(p.lr_actor));
    critic_opt_ =
        std::make_unique<torch::optim::Adam>(critic_->parameters(), torch::optim::AdamOptions(p.common.lr));
    addWithTarget("actor", *actor_, *actor_target_);
    addWithTarget("critic", *critic_, *critic_target_);
    addOptimizer("actor_optimizer", *actor_opt_);
    addOptimizer("critic_optimizer", *critic_opt_);
  }

  HybridAction act(std::span<const double> observation) override {
    torch::Tensor a;
    {
      c10::InferenceMode guard;
      a = bounded(actor_->forward(observationTensor(observation))).reshape({kContinuousDim});
    }
    a = a.clone();  // a normal tensor again (inference tensors cannot be written outside InferenceMode)
    if (training_) {
      // Uniform actions during warm-up, then Gaussian noise around the actor's.
      if (env_steps_ < params_.replay.schedule.warmup_steps) {
        for (int i = 0; i < kContinuousDim; ++i) a[i] = rng_.uniform(-1.0, 1.0);
      } else {
        for (int i = 0; i < kContinuousDim; ++i)
          a[i] = std::clamp(a[i].item<double>() + params_.action_noise * rng_.normal(), -1.0, 1.0);
      }
    }
    last_ = a;
    return fromContinuous(a);
  }

  void gradientStep() override {
    const TensorBatch b = sample();
    torch::Tensor y;
    {
      torch::NoGradGuard guard;
      const torch::Tensor a2 = bounded(actor_target_->forward(b.s2));
      y = b.r + b.discount * critic_target_->forward(torch::cat({b.s2, a2}, 1)).squeeze(1);
    }
    const torch::Tensor q = critic_->forward(torch::cat({b.s, b.a}, 1)).squeeze(1);
    const torch::Tensor q_loss = (b.weights * (y - q).pow(2)).mean();
    critic_opt_->zero_grad();
    q_loss.backward();
    clipGradients(*critic_, params_.common.grad_clip);
    critic_opt_->step();
    const torch::Tensor a = actor_->forward(b.s);
    torch::Tensor actor_loss;
    actor_opt_->zero_grad();
    if (tanh_) {
      actor_loss = -critic_->forward(torch::cat({b.s, torch::tanh(a)}, 1)).mean();
      actor_loss.backward();
    } else {
      const torch::Tensor a_leaf = a.detach().requires_grad_(true);
      const torch::Tensor objective = critic_->forward(torch::cat({b.s, a_leaf}, 1)).mean();
      a.backward(invertedGradient(torch::autograd::grad({objective}, {a_leaf})[0], a));
      actor_loss = -objective;
    }
    clipGradients(*actor_, params_.common.grad_clip);
    actor_opt_->step();
    softUpdate(*actor_target_, *actor_, params_.replay.tau);
    softUpdate(*critic_target_, *critic_, params_.replay.tau);
    reprioritize(b, y - q);
    recordLoss("q_loss", q_loss.item<double>());
    recordLoss("actor_loss", actor_loss.item<double>());
    addStat("mean_q", q.mean().item<double>());
  }

 private:
  std::vector<double> storedAction(const HybridAction&) const override {
    const torch::Tensor v = last_.contiguous();
    return {v.data_ptr<float>(), v.data_ptr<float>() + kContinuousDim};
  }

  /// The actor's output as an action in [-1, 1]: tanh, or clamped (inverting gradients keep it inside).
  torch::Tensor bounded(const torch::Tensor& out) const {
    return tanh_ ? torch::tanh(out) : out.clamp(-1.0, 1.0);
  }

  const DdpgParams params_;
  const bool tanh_ = params_.actor_output == ActorOutput::Tanh;
  torch::nn::Sequential actor_{nullptr}, actor_target_{nullptr}, critic_{nullptr}, critic_target_{nullptr};
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_;
  torch::Tensor last_ = torch::zeros({kContinuousDim});
};

}  // namespace

// Searched by `auvlab tune` (docs/tuning.md): both step sizes, the discount, the exploration noise and
// the replay's batch and n.
std::vector<ParamDecl> ddpgParams() {
  return withSearch(declareParams(DdpgParams{}), {{"lr", ParamSearch::range(1e-4, 3e-3, true)},
                                                  {"lr_actor", ParamSearch::range(1e-5, 1e-3, true)},
                                                  {"gamma", ParamSearch::range(0.9, 0.995)},
                                                  {"action_noise", ParamSearch::range(0.05, 0.6)},
                                                  {"batch_size", ParamSearch::range(32, 256, true)},
                                                  {"n_step", ParamSearch::range(1, 5)}});
}
std::unique_ptr<TorchLearner> makeDdpg(std::string alias, const ObservationLayout& layout,
                                       const ParamSet& p) {
  return std::make_unique<DdpgLearner>(std::move(alias), layout, p, readParams<DdpgParams>(p));
}

}  // namespace auvlab::learning
