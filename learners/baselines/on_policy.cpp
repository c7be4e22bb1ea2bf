// The on-policy baselines share a hybrid policy and the rollout machinery; they differ in the update:
//
//   ac    advantage actor-critic (Mnih et al. 2016, A2C: synchronous, one gradient step per rollout)
//   ppo   PPO with the clipped surrogate objective and GAE (Schulman et al. 2017; 2016)
//   trpo  TRPO (Schulman et al. 2015): natural-gradient step by conjugate gradient on Fisher-vector
//         products (the Hessian of the mean KL), a backtracking line search under max_kl, and the value
//         function fitted by Adam
//
// The policy is hybrid (as in H-PPO, Fan et al. 2019): a categorical head over the five maneuvers and a
// Gaussian over the four parameters (state-dependent means, learned log-stds). The log-probability of
// an action is log pi(d) + log N(c_d) for the chosen maneuver's parameter only (hold has none): the
// other parameters do not act on the environment. Greedy evaluation takes argmax d and the means.
// Rollouts of `rollout_steps` transitions span episodes; a rollout ending mid-episode (or at the step
// limit) bootstraps from V(s'). Unfinished rollouts are part of the checkpoint.
#include <cmath>

#include "baselines.h"
#include "checked_save.h"
#include "torch_learner.h"

namespace auvlab::learning {
namespace {

enum class Update { A2C, PPO, TRPO };

struct OnPolicyParams {
  CommonParams common;
  long rollout_steps = 256;
  double gae_lambda = 0.95;
  long epochs = 10;
  long minibatch = 64;
  double clip = 0.2;
  double value_coef = 0.5;
  double entropy_coef = 0.001;
  double max_kl = 0.01;
  double cg_damping = 0.1;
  long cg_iterations = 10;
  bool normalize_advantages = true;
};
template <class V>
void describe(V& v, OnPolicyParams& p) {
  describe(v, p.common);
  v.field("rollout_steps", p.rollout_steps, {.min = 2, .max = 1000000, .doc = "transitions per update"});
  v.field("gae_lambda", p.gae_lambda, {.min = 0.0, .max = 1.0, .doc = "GAE lambda (1: Monte Carlo returns)"});
  v.field("epochs", p.epochs,
          {.min = 1, .max = 1000, .doc = "passes over a rollout (PPO; TRPO's value fit)"});
  v.field("minibatch", p.minibatch, {.min = 1, .max = 100000, .doc = "PPO minibatch size"});
  v.field("clip", p.clip, {.min = 0.0, .max = 1.0, .doc = "PPO clip range"});
  v.field("value_coef", p.value_coef, {.min = 0.0, .max = 100.0, .doc = "weight of the value loss"});
  v.field("entropy_coef", p.entropy_coef, {.min = 0.0, .max = 10.0, .doc = "weight of the entropy bonus"});
  v.field("max_kl", p.max_kl, {.min = 1e-6, .max = 1.0, .doc = "TRPO trust region (mean KL)"});
  v.field("cg_damping", p.cg_damping, {.min = 0.0, .max = 10.0, .doc = "TRPO Fisher damping"});
  v.field("cg_iterations", p.cg_iterations,
          {.min = 1, .max = 100, .doc = "TRPO conjugate-gradient iterations"});
  v.field("normalize_advantages", p.normalize_advantages,
          {.doc = "scale the rollout's advantages to zero mean, unit variance"});
}

struct HybridPolicyImpl : torch::nn::Module {
  HybridPolicyImpl(int64_t obs, int64_t hidden) {
    trunk = register_module("trunk", mlp(obs, {hidden}, hidden));
    logits = register_module("logits", torch::nn::Linear(hidden, kManeuvers));
    mean = register_module("mean", torch::nn::Linear(hidden, kActionParams));
    log_std = register_parameter("log_std", torch::full({kActionParams}, -0.5));
  }
  /// Logits [B, 5] and parameter means [B, 4].
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& s) {
    const torch::Tensor h = torch::tanh(trunk->forward(s));
    return {logits->forward(h), torch::tanh(mean->forward(h))};
  }
  /// log pi(d, c_d | s) and the entropy of the policy, per row.
  std::pair<torch::Tensor, torch::Tensor> logProb(const torch::Tensor& s, const torch::Tensor& d,
                                                  const torch::Tensor& c) {
    auto [lg, mu] = forward(s);
    const torch::Tensor logp_d = torch::log_softmax(lg, 1);
    const torch::Tensor std = log_std.clamp(-4.0, 1.0).exp();
    const torch::Tensor logn =
        -0.5 * ((c - mu) / std).pow(2) - std.log() - 0.5 * std::log(2 * M_PI);  // [B, 4]
    const torch::Tensor has_param = (d < kActionParams).to(torch::kFloat32);
    const torch::Tensor logn_d =
        logn.gather(1, d.clamp_max(kActionParams - 1).unsqueeze(1)).squeeze(1) * has_param;
    const torch::Tensor logp = logp_d.gather(1, d.unsqueeze(1)).squeeze(1) + logn_d;
    const torch::Tensor probs = logp_d.exp();
    const torch::Tensor gauss_entropy = (0.5 + 0.5 * std::log(2 * M_PI) + std.log()).sum();
    const torch::Tensor entropy = -(probs * logp_d).sum(1) + gauss_entropy / kActionParams;
    return {logp, entropy};
  }
  torch::nn::Sequential trunk{nullptr};
  torch::nn::Linear logits{nullptr}, mean{nullptr};
  torch::Tensor log_std;
};
TORCH_MODULE(HybridPolicy);

class OnPolicyLearner final : public TorchLearner {
 public:
  OnPolicyLearner(std::string alias, Update kind, const ObservationLayout& layout, const ParamSet& given,
                  const OnPolicyParams& p)
      : TorchLearner(std::move(alias), layout, given, p.common.seed, p.common.threads,
                     {"policy_loss", "value_loss", "entropy", "kl"}),
        params_(p),
        kind_(kind) {
    const int64_t h = p.common.hidden;
    policy_ = HybridPolicy(layout.dim(), h);
    value_ = mlp(layout.dim(), {h, h}, 1);
    if (kind_ != Update::TRPO) {
      std::vector<torch::Tensor> all = policy_->parameters();
      for (const auto& t : value_->parameters()) all.push_back(t);
      opt_ = std::make_unique<torch::optim::Adam>(all, torch::optim::AdamOptions(p.common.lr));
      addOptimizer("optimizer", *opt_);
    } else {
      opt_ =
          std::make_unique<torch::optim::Adam>(value_->parameters(), torch::optim::AdamOptions(p.common.lr));
      addOptimizer("value_optimizer", *opt_);
    }
    addModule("policy", *policy_);
    addModule("value", *value_);
  }

  HybridAction act(std::span<const double> observation) override {
    c10::InferenceMode guard;
    auto [lg, mu] = policy_->forward(observationTensor(observation));
    HybridAction a;
    if (!training_) {
      a.d = static_cast<int>(lg.argmax(1).item<int64_t>());
      for (int k = 0; k < kActionParams; ++k) a.c[static_cast<std::size_t>(k)] = mu[0][k].item<double>();
      return a;
    }
    // Sample from our own generator (the exploration stream is part of the checkpoint).
    const torch::Tensor probs = torch::softmax(lg, 1);
    double u = rng_.uniform(), acc = 0;
    a.d = kManeuvers - 1;
    for (int i = 0; i < kManeuvers; ++i) {
      acc += probs[0][i].item<double>();
      if (u < acc) {
        a.d = i;
        break;
      }
    }
    const torch::Tensor std = policy_->log_std.clamp(-4.0, 1.0).exp();
    for (int k = 0; k < kActionParams; ++k)
      a.c[static_cast<std::size_t>(k)] = mu[0][k].item<double>() + std[k].item<double>() * rng_.normal();
    return a;
  }

  void observe(const Transition& t) override {
    if (!training_) return;
    obs_.insert(obs_.end(), t.observation->begin(), t.observation->end());
    next_obs_.insert(next_obs_.end(), t.next_observation->begin(), t.next_observation->end());
    d_.push_back(t.action.d);
    for (double c : t.action.c) c_.push_back(static_cast<float>(c));
    reward_.push_back(static_cast<float>(t.reward));
    terminal_.push_back(t.terminal ? 1.f : 0.f);
    ends_.push_back(t.terminal || t.truncated ? 1.f : 0.f);
    ++env_steps_;
  }

  int update() override {
    if (!training_ || static_cast<long>(d_.size()) < params_.rollout_steps) return 0;
    const int64_t T = static_cast<int64_t>(d_.size());
    const torch::Tensor s = rows(obs_, T, obs_dim_), s2 = rows(next_obs_, T, obs_dim_);
    const torch::Tensor c = rows(c_, T, kActionParams);
    const torch::Tensor d = torch::tensor(d_, torch::kLong);
    auto [adv, ret] = advantages(s, s2);
    torch::Tensor old_logp;
    {
      torch::NoGradGuard guard;
      old_logp = std::get<0>(policy_->logProb(s, d, c));
    }
    if (kind_ == Update::TRPO)
      trpoStep(s, d, c, adv, old_logp);
    else
      gradientSteps(s, d, c, adv, ret, old_logp);
    if (kind_ == Update::TRPO) fitValue(s, ret);
    for (auto* v : {&obs_, &next_obs_, &c_, &reward_, &terminal_, &ends_}) v->clear();
    d_.clear();
    ++updates_;
    return 1;
  }

 private:
  /// GAE(lambda) advantages (normalized over the rollout if `normalize_advantages`) and the value targets.
  std::pair<torch::Tensor, torch::Tensor> advantages(const torch::Tensor& s, const torch::Tensor& s2) {
    torch::NoGradGuard guard;
    const torch::Tensor v = value_->forward(s).squeeze(1).contiguous();
    const torch::Tensor v2 = value_->forward(s2).squeeze(1).contiguous();
    const int64_t T = s.size(0);
    const double gamma = params_.common.gamma, lambda = params_.gae_lambda;
    std::vector<float> adv(static_cast<std::size_t>(T));
    double running = 0;
    for (int64_t t = T - 1; t >= 0; --t) {
      const auto i = static_cast<std::size_t>(t);
      const double boot = terminal_[i] > 0 ? 0.0 : gamma * v2[t].item<double>();
      const double delta = reward_[i] + boot - v[t].item<double>();
      // A new episode starts after an end: do not carry the advantage across it.
      running = delta + (ends_[i] > 0 ? 0.0 : gamma * lambda * running);
      adv[i] = static_cast<float>(running);
    }
    const torch::Tensor a = torch::tensor(adv);
    const torch::Tensor ret = a + v;
    if (!params_.normalize_advantages) return {a, ret};
    return {(a - a.mean()) / (a.std() + 1e-8), ret};
  }

  void gradientSteps(const torch::Tensor& s, const torch::Tensor& d, const torch::Tensor& c,
                     const torch::Tensor& adv, const torch::Tensor& ret, const torch::Tensor& old_logp) {
    const int64_t T = s.size(0);
    const int epochs = kind_ == Update::PPO ? static_cast<int>(params_.epochs) : 1;
    const int64_t mb = kind_ == Update::PPO ? std::min<int64_t>(params_.minibatch, T) : T;
    for (int e = 0; e < epochs; ++e) {
      // A shuffled order from our own generator (part of the checkpointed state).
      std::vector<int64_t> order(static_cast<std::size_t>(T));
      for (int64_t i = 0; i < T; ++i) order[static_cast<std::size_t>(i)] = i;
      for (int64_t i = T - 1; i > 0; --i)
        std::swap(order[static_cast<std::size_t>(i)], order[rng_.below(static_cast<std::uint64_t>(i + 1))]);
      const torch::Tensor perm = torch::tensor(order, torch::kLong);
      for (int64_t start = 0; start + mb <= T; start += mb) {
        const torch::Tensor idx = perm.narrow(0, start, mb);
        auto [logp, entropy] =
            policy_->logProb(s.index_select(0, idx), d.index_select(0, idx), c.index_select(0, idx));
        const torch::Tensor a = adv.index_select(0, idx);
        torch::Tensor policy_loss;
        if (kind_ == Update::PPO) {
          const torch::Tensor ratio = (logp - old_logp.index_select(0, idx)).exp();
          const double eps = params_.clip;
          policy_loss = -torch::min(ratio * a, ratio.clamp(1 - eps, 1 + eps) * a).mean();
        } else {
          policy_loss = -(logp * a).mean();
        }
        const torch::Tensor value_loss =
            (value_->forward(s.index_select(0, idx)).squeeze(1) - ret.index_select(0, idx)).pow(2).mean();
        const torch::Tensor loss =
            policy_loss + params_.value_coef * value_loss - params_.entropy_coef * entropy.mean();
        opt_->zero_grad();
        loss.backward();
        clipGradients(*policy_, params_.common.grad_clip);
        clipGradients(*value_, params_.common.grad_clip);
        opt_->step();
        record(policy_loss.item<double>(), value_loss.item<double>(), entropy.mean().item<double>());
      }
    }
  }

  void trpoStep(const torch::Tensor& s, const torch::Tensor& d, const torch::Tensor& c,
                const torch::Tensor& adv, const torch::Tensor& old_logp) {
    std::vector<torch::Tensor> params = policy_->parameters();
    auto surrogate = [&] {
      return (std::get<0>(policy_->logProb(s, d, c)) - old_logp).exp().mul(adv).mean();
    };
    // Mean KL(old || new) of the categorical part plus the Gaussian part, old detached.
    torch::Tensor old_probs, old_mu, old_log_std;
    {
      torch::NoGradGuard guard;
      auto [lg, mu] = policy_->forward(s);
      old_probs = torch::softmax(lg, 1);
      old_mu = mu;
      old_log_std = policy_->log_std.clamp(-4.0, 1.0).clone();
    }
    auto meanKl = [&] {
      auto [lg, mu] = policy_->forward(s);
      const torch::Tensor kl_d = (old_probs * (old_probs.log() - torch::log_softmax(lg, 1))).sum(1);
      const torch::Tensor ls = policy_->log_std.clamp(-4.0, 1.0);
      const torch::Tensor kl_c =
          (ls - old_log_std + (old_log_std.exp().pow(2) + (old_mu - mu).pow(2)) / (2 * ls.exp().pow(2)) - 0.5)
              .sum(1);
      return (kl_d + kl_c).mean();
    };
    auto flatGrad = [&](const torch::Tensor& y, bool graph) {
      std::vector<torch::Tensor> g = torch::autograd::grad({y}, params, {}, graph, graph, true);
      for (std::size_t i = 0; i < g.size(); ++i)
        if (!g[i].defined()) g[i] = torch::zeros_like(params[i]);
      std::vector<torch::Tensor> flat;
      for (auto& x : g) flat.push_back(x.reshape({-1}));
      return torch::cat(flat);
    };
    const torch::Tensor loss = surrogate();
    const torch::Tensor g = flatGrad(loss, false).detach();
    const double damping = params_.cg_damping;
    auto fisherVector = [&](const torch::Tensor& v) {
      const torch::Tensor kl_grad = flatGrad(meanKl(), true);
      return flatGrad((kl_grad * v).sum(), false).detach() + damping * v;
    };
    // Conjugate gradient for F x = g.
    torch::Tensor x = torch::zeros_like(g), r = g.clone(), p = g.clone();
    double rr = r.dot(r).item<double>();
    for (int i = 0; i < params_.cg_iterations && rr > 1e-10; ++i) {
      const torch::Tensor Fp = fisherVector(p);
      const double alpha = rr / (p.dot(Fp).item<double>() + 1e-12);
      x += alpha * p;
      r -= alpha * Fp;
      const double rr_new = r.dot(r).item<double>();
      p = r + (rr_new / rr) * p;
      rr = rr_new;
    }
    const double shs = 0.5 * x.dot(fisherVector(x)).item<double>();
    const double max_kl = params_.max_kl;
    const torch::Tensor full_step = x * std::sqrt(max_kl / std::max(shs, 1e-12));
    torch::Tensor old_flat;
    {
      std::vector<torch::Tensor> flat;
      for (auto& q : params) flat.push_back(q.detach().reshape({-1}));
      old_flat = torch::cat(flat).clone();
    }
    auto setFlat = [&](const torch::Tensor& v) {
      torch::NoGradGuard guard;
      int64_t off = 0;
      for (auto& q : params) {
        q.copy_(v.narrow(0, off, q.numel()).view(q.sizes()));
        off += q.numel();
      }
    };
    const double old_loss = loss.item<double>();
    double kl = 0;
    bool accepted = false;
    for (int k = 0; k < 10 && !accepted; ++k) {
      const double frac = std::pow(0.5, k);
      setFlat(old_flat + frac * full_step);
      torch::NoGradGuard guard;
      kl = meanKl().item<double>();
      accepted = surrogate().item<double>() > old_loss && kl <= 1.5 * max_kl;
    }
    if (!accepted) setFlat(old_flat);
    addStat("kl", accepted ? kl : 0.0);
    torch::NoGradGuard guard;
    record(-loss.item<double>(), 0.0, std::get<1>(policy_->logProb(s, d, c)).mean().item<double>());
  }

  void fitValue(const torch::Tensor& s, const torch::Tensor& ret) {
    for (int e = 0; e < params_.epochs; ++e) {
      const torch::Tensor value_loss = (value_->forward(s).squeeze(1) - ret).pow(2).mean();
      opt_->zero_grad();
      value_loss.backward();
      opt_->step();
      recordLoss("value_loss", value_loss.item<double>());
    }
  }

  void record(double policy_loss, double value_loss, double entropy) {
    recordLoss("policy_loss", policy_loss);
    if (kind_ != Update::TRPO) recordLoss("value_loss", value_loss);
    addStat("entropy", entropy);
  }

  void saveExtra(const std::string& dir) const override {
    // The unfinished rollout, so that a resumed run continues it exactly.
    std::vector<torch::Tensor> parts = {torch::tensor(obs_),
                                        torch::tensor(next_obs_),
                                        torch::tensor(c_),
                                        torch::tensor(reward_),
                                        torch::tensor(terminal_),
                                        torch::tensor(ends_),
                                        torch::tensor(d_, torch::kLong)};
    if (d_.empty()) parts.back() = torch::zeros({0}, torch::kLong);
    saveCheckedFile(dir + "/rollout.pt", [&](std::ostream& out) { torch::save(parts, out); });
  }
  void loadExtra(const std::string& dir) override {
    std::vector<torch::Tensor> parts;
    torch::load(parts, dir + "/rollout.pt");
    auto floats = [](const torch::Tensor& t) {
      const torch::Tensor c = t.to(torch::kFloat32).contiguous();
      return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    };
    obs_ = floats(parts[0]);
    next_obs_ = floats(parts[1]);
    c_ = floats(parts[2]);
    reward_ = floats(parts[3]);
    terminal_ = floats(parts[4]);
    ends_ = floats(parts[5]);
    const torch::Tensor d = parts[6].contiguous();
    d_.assign(d.data_ptr<int64_t>(), d.data_ptr<int64_t>() + d.numel());
  }

  const OnPolicyParams params_;
  const Update kind_;
  HybridPolicy policy_{nullptr};
  torch::nn::Sequential value_{nullptr};
  std::unique_ptr<torch::optim::Adam> opt_;
  std::vector<float> obs_, next_obs_, c_, reward_, terminal_, ends_;
  std::vector<int64_t> d_;
};

OnPolicyParams onPolicyDefaults(double lr, long rollout, long epochs, double entropy, double max_kl = 0.01,
                                double gamma = 0.95, bool normalize = true) {
  OnPolicyParams p;
  p.common.lr = lr;
  p.common.gamma = gamma;
  p.rollout_steps = rollout;
  p.epochs = epochs;
  p.entropy_coef = entropy;
  p.max_kl = max_kl;
  p.normalize_advantages = normalize;
  return p;
}
OnPolicyParams ppoDefaults() {
  return onPolicyDefaults(3e-4, 256, 10, 0.001);
}
OnPolicyParams a2cDefaults() {
  return onPolicyDefaults(7e-4, 5, 1, 0.01, 0.01, 0.99, false);
}
OnPolicyParams trpoDefaults() {
  return onPolicyDefaults(1e-3, 256, 5, 0.0, 0.05, 0.99);
}

}  // namespace

// PPO: 10 epochs as Schulman et al. 2017 (MuJoCo) and SB3; 256-step rollouts (measured on
// learning_basic: 1024 steps, 4 epochs and entropy 0.01 left the policy near uniform after 200 episodes).
// Searched by `auvlab tune` (docs/tuning.md): the step size, the discount, the clip range, the epochs,
// the entropy bonus and the rollout length.
std::vector<ParamDecl> ppoParams() {
  return withSearch(declareParams(ppoDefaults()), {{"lr", ParamSearch::range(3e-5, 3e-3, true)},
                                                   {"gamma", ParamSearch::range(0.9, 0.995)},
                                                   {"clip", ParamSearch::range(0.1, 0.4)},
                                                   {"epochs", ParamSearch::range(3, 20)},
                                                   {"entropy_coef", ParamSearch::range(1e-4, 0.03, true)},
                                                   {"rollout_steps", ParamSearch::range(64, 1024, true)}});
}
// A2C: Mnih et al. 2016's t_max = 5 steps per update, gamma 0.99, and no advantage normalization (A3C
// has none). Measured on learning_basic: rollouts of 16-256 steps (gamma 0.95 or 0.99, entropy 0-0.1,
// normalized or not) stayed at 4-8% success after 2,000-3,000 episodes, the greedy policy stopping
// and drifting; 5 steps with gamma 0.99 reached 82% after 1,000 (seed 1) and 92-96% after 3,000
// (seeds 1-3).
// Searched by `auvlab tune` (docs/tuning.md): the step size, the discount, the entropy bonus, the
// rollout length and GAE's lambda.
std::vector<ParamDecl> a2cParams() {
  return withSearch(declareParams(a2cDefaults()), {{"lr", ParamSearch::range(1e-4, 3e-3, true)},
                                                   {"gamma", ParamSearch::range(0.9, 0.995)},
                                                   {"entropy_coef", ParamSearch::range(1e-3, 0.1, true)},
                                                   {"rollout_steps", ParamSearch::range(5, 64, true)},
                                                   {"gae_lambda", ParamSearch::range(0.9, 1.0)}});
}
// TRPO: 256-step rollouts, a 0.05 trust region and gamma 0.99 (measured on learning_basic, 2,000
// episodes: with gamma 0.95 seeds 2-4 stayed at 2-10% success, with 0.99 seeds 2-5 reached 94-100%;
// 1024 steps and max_kl 0.01 reached 4% in 1,000 episodes).
// Searched by `auvlab tune` (docs/tuning.md): the trust region, the value function's step size, the
// discount, the rollout length and GAE's lambda.
std::vector<ParamDecl> trpoParams() {
  return withSearch(declareParams(trpoDefaults()), {{"max_kl", ParamSearch::range(0.005, 0.1, true)},
                                                    {"lr", ParamSearch::range(1e-4, 3e-3, true)},
                                                    {"gamma", ParamSearch::range(0.9, 0.995)},
                                                    {"rollout_steps", ParamSearch::range(128, 1024, true)},
                                                    {"gae_lambda", ParamSearch::range(0.9, 1.0)}});
}
std::unique_ptr<TorchLearner> makePpo(std::string alias, const ObservationLayout& l, const ParamSet& p) {
  return std::make_unique<OnPolicyLearner>(std::move(alias), Update::PPO, l, p,
                                           readParams<OnPolicyParams>(p));
}
std::unique_ptr<TorchLearner> makeA2c(std::string alias, const ObservationLayout& l, const ParamSet& p) {
  return std::make_unique<OnPolicyLearner>(std::move(alias), Update::A2C, l, p,
                                           readParams<OnPolicyParams>(p));
}
std::unique_ptr<TorchLearner> makeTrpo(std::string alias, const ObservationLayout& l, const ParamSet& p) {
  return std::make_unique<OnPolicyLearner>(std::move(alias), Update::TRPO, l, p,
                                           readParams<OnPolicyParams>(p));
}

}  // namespace auvlab::learning
