#include "dhea_mecd_learner.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>

#include "auvlab/plugin/registry.h"
#include "exploration.h"
#include "torch_learner.h"

namespace auvlab::dhea {
namespace fs = std::filesystem;

std::vector<ParamDecl> declaredParams() {
  return {
      ParamDecl::integer("experts", 5, 1, 64, "N, number of experts (Table 1)"),
      ParamDecl::integer("top_k", 2, 1, 64, "k, experts selected per step (Table 1)"),
      ParamDecl::real("lr_experts", 1e-3, 1e-7, 1.0, "alpha, expert (and encoder) learning rate (Table 1)"),
      ParamDecl::real("lr_actor", 1e-3, 1e-7, 1.0, "beta, continuous network learning rate (Table 1)"),
      ParamDecl::real("gamma", 0.95, 0.0, 0.9999, "discount factor (Table 1)"),
      ParamDecl::integer("target_update_interval", 200, 1, 1000000,
                         "T_update, updates between hard target copies"),
      ParamDecl::real("tau", 0.005, 0.0, 1.0, "soft target update rate"),
      ParamDecl::text("target_update", "both", {"soft", "hard", "both"},
                      "how targets follow the online networks"),
      ParamDecl::integer("batch_size", 64, 1, 4096, "B_batch (Table 1)"),
      ParamDecl::integer("buffer_size", 200000, 100, 10000000, "M, replay capacity (Table 1)"),
      ParamDecl::real("grad_clip", 1.0, 0.0, 1000.0, "gradient-norm clipping (Table 1)"),
      ParamDecl::real("epsilon_start", 1.0, 0.0, 1.0, "epsilon_0 (Table 1)"),
      ParamDecl::real("epsilon_decay", 0.0002, 0.0, 1.0, "lambda_epsilon per environment step (Table 1)"),
      ParamDecl::real("epsilon_min", 0.05, 0.0, 1.0, "floor of epsilon"),
      ParamDecl::real("action_noise", 0.2, 0.0, 2.0,
                      "std of the Gaussian exploration noise on c (greedy steps)"),
      ParamDecl::integer("n_step", 3, 1, 100,
                         "n of the n-step TD target (1: Eq. 32's one-step target; learners/common/n_step.h)"),
      ParamDecl::integer("warmup_steps", 1000, 1, 10000000, "transitions collected before the first update"),
      ParamDecl::integer("update_every", 1, 1, 1000, "environment steps per gradient update"),
      ParamDecl::real("per_alpha", 0.6, 0.0, 1.0, "prioritization exponent"),
      ParamDecl::real("per_beta", 0.4, 0.0, 1.0, "initial importance-sampling exponent, annealed to 1"),
      ParamDecl::integer("per_beta_steps", 100000, 1, 100000000, "updates over which beta reaches 1"),
      ParamDecl::real(
          "balance_weight", 0.01, 0.0, 10.0,
          "weight of the load-balancing loss (squared coefficient of variation of expert importance)"),
      ParamDecl::text("encoder", "dhea", {"dhea", "flat"}, "ablation: dhea (Sec. 5.1) or a flat MLP"),
      ParamDecl::text("decision", "mecd", {"mecd", "single"}, "ablation: mecd (Sec. 5.2) or one expert"),
      ParamDecl::flag("param_masking", true,
                      "Q(z, d, c) sees only maneuver d's parameter (MP-DQN's multi-pass; off: all of c)"),
      ParamDecl::text("actor_output", "inverting_gradients", {"tanh", "inverting_gradients"},
                      "bound c by tanh (Eq. 25) or by inverting gradients (Hausknecht and Stone 2016)"),
      ParamDecl::text("actor_objective", "replay_action", {"replay_action", "all_actions"},
                      "Eq. 35 with the replayed d_j, or summed over every d (P-DQN)"),
      ParamDecl::integer("encoder_width", 64, 8, 4096, "d, encoder width"),
      ParamDecl::integer("token_dim", 48, 6, 4096, "n, token width (divisible by the 6 heads)"),
      ParamDecl::integer("z_dim", 64, 4, 4096, "policy embedding width"),
      ParamDecl::integer("expert_hidden", 64, 4, 4096, "expert GRU-MLP width"),
      ParamDecl::real("dropout", 0.1, 0.0, 0.9, "dropout in the feed-forward and projection blocks"),
      ParamDecl::integer("threads", 1, 1, 2,
                         "CPU threads of an update: 1 in sequence, 2 with the target pass beside the "
                         "online pass (torch's intra-op threads stay 1)"),
      ParamDecl::integer("seed", 1, 0, 2000000000, "network initialization and sampling seed"),
  };
}

namespace {
/// Buffers (BatchNorm running statistics) follow the online networks exactly; parameters are copied or
/// blended through their flat views (learners/common/flat_parameters.h).
void copyFloatingBuffers(torch::nn::Module& to, const torch::nn::Module& from) {
  torch::NoGradGuard guard;
  auto dst_b = to.named_buffers(), src_b = from.named_buffers();
  for (auto& b : dst_b)
    if (b.value().is_floating_point()) b.value().copy_(src_b[b.key()]);
}
std::vector<torch::Tensor> concat(std::vector<torch::Tensor> a, const std::vector<torch::Tensor>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

DheaMecdLearner::DheaMecdLearner(const ObservationLayout& layout, const ParamSet& p) : params_(p) {
  for (int g = 0; g < 4; ++g)
    net_.group_sizes[static_cast<std::size_t>(g)] = layout.size[static_cast<std::size_t>(g)];
  const bool single = p.text("decision") == "single";  // ablation: one expert, no gating
  net_.experts = single ? 1 : static_cast<int>(p.integer("experts"));
  net_.top_k = single ? 1 : static_cast<int>(std::min(p.integer("top_k"), p.integer("experts")));
  net_.flat_encoder = p.text("encoder") == "flat";
  net_.encoder_width = static_cast<int>(p.integer("encoder_width"));
  net_.token_dim = static_cast<int>(p.integer("token_dim"));
  net_.z_dim = static_cast<int>(p.integer("z_dim"));
  net_.expert_hidden = static_cast<int>(p.integer("expert_hidden"));
  net_.dropout = p.real("dropout");
  net_.tanh_actor = p.text("actor_output") == "tanh";
  if (net_.token_dim % net_.heads != 0)
    throw ConfigError("dhea_mecd: token_dim " + std::to_string(net_.token_dim) +
                      " must be divisible by 6 heads");
  // Splitting single ops of a batch-64 network over threads cost more than it saved (measured:
  // 13 ms per update on two intra-op threads, 9.6 ms on one); a second thread runs the target pass.
  learning::setComputeThreads(1);
  at::globalContext().setFlushDenormal(true);
  torch::manual_seed(static_cast<std::uint64_t>(p.integer("seed")));
  encoder_ = Encoder(net_);
  actor_ = Actor(net_);
  experts_ = Experts(net_);
  target_encoder_ = Encoder(net_);
  target_actor_ = Actor(net_);
  target_experts_ = Experts(net_);
  critic_params_ = learning::FlatParameters(concat(encoder_->parameters(), experts_->parameters()));
  actor_params_ = learning::FlatParameters(actor_->parameters());
  target_critic_params_ =
      learning::FlatParameters(concat(target_encoder_->parameters(), target_experts_->parameters()));
  target_actor_params_ = learning::FlatParameters(target_actor_->parameters());
  hardUpdateTargets();
  target_encoder_->eval();
  target_actor_->eval();
  target_experts_->eval();
  critic_opt_ = std::make_unique<learning::FlatAdam>(critic_params_, p.real("lr_experts"));
  actor_opt_ = std::make_unique<learning::FlatAdam>(actor_params_, p.real("lr_actor"));
  replay_ = std::make_unique<learning::PrioritizedReplay>(
      static_cast<std::size_t>(p.integer("buffer_size")), layout.dim(), kActionParams, p.real("per_alpha"),
      Rng::derive(static_cast<std::uint64_t>(p.integer("seed")), "replay"));
  n_step_ =
      std::make_unique<learning::NStepAccumulator>(static_cast<int>(p.integer("n_step")), p.real("gamma"));
  rng_.reseed(Rng::derive(static_cast<std::uint64_t>(p.integer("seed")), "explore"));
  expert_counts_.assign(static_cast<std::size_t>(net_.experts), 0);
}

void DheaMecdLearner::hardUpdateTargets() {
  target_critic_params_.copyFrom(critic_params_);
  target_actor_params_.copyFrom(actor_params_);
  copyFloatingBuffers(*target_encoder_, *encoder_);
  copyFloatingBuffers(*target_experts_, *experts_);
}

double DheaMecdLearner::epsilon() const {
  const double e0 = params_.real("epsilon_start"), emin = std::min(params_.real("epsilon_min"), e0);
  return emin + (e0 - emin) * std::exp(-params_.real("epsilon_decay") * static_cast<double>(env_steps_));
}

void DheaMecdLearner::beginEpisode(const TrackingEnv&, std::uint64_t) {
  sum_q_loss_ = sum_actor_loss_ = sum_q_ = sum_entropy_ = 0;
  episode_updates_ = episode_acts_ = 0;
  std::fill(expert_counts_.begin(), expert_counts_.end(), 0);
}

HybridAction DheaMecdLearner::greedy(const std::vector<double>& obs, torch::Tensor* alpha_out) {
  c10::InferenceMode guard;
  encoder_->eval();
  actor_->eval();
  experts_->eval();
  std::vector<float> f(obs.begin(), obs.end());
  const torch::Tensor s = torch::from_blob(f.data(), {1, static_cast<int64_t>(f.size())}, torch::kFloat32);
  const torch::Tensor z = encoder_(s);
  const torch::Tensor c = actor_(z);  // Eq. 25
  torch::Tensor alpha;
  const torch::Tensor q = allManeuvers(*experts_, z, c, &alpha);  // Eq. 29
  HybridAction a;
  a.d = static_cast<int>(q.argmax(1).item<int64_t>());  // Eq. 30
  const auto acc = c.accessor<float, 2>();
  for (int k = 0; k < kActionParams; ++k)
    a.c[static_cast<std::size_t>(k)] = std::clamp(static_cast<double>(acc[0][k]), -1.0, 1.0);
  if (alpha_out) *alpha_out = alpha;
  return a;
}

HybridAction DheaMecdLearner::act(const TrackingEnv& env) {
  torch::Tensor alpha;
  HybridAction a = greedy(env.observation(), &alpha);
  ++episode_acts_;
  const auto w = alpha.accessor<float, 2>();
  double entropy = 0;
  for (int i = 0; i < net_.experts; ++i) {
    if (w[0][i] > 0) {
      ++expert_counts_[static_cast<std::size_t>(i)];
      entropy -= w[0][i] * std::log(w[0][i]);
    }
  }
  sum_entropy_ += entropy;
  if (!training_) return a;
  return learning::explore(a, rng_, epsilon(), params_.real("action_noise"));
}

void DheaMecdLearner::observe(const Transition& t) {
  if (!training_) return;
  // A step-limit end is not terminal: the target still bootstraps from s'.
  n_step_->push(t, {},
                [&](const std::vector<double>& s, const HybridAction& a, const std::vector<double>&,
                    double ret, const std::vector<double>& s_n,
                    double discount) { replay_->add(s, a.d, a.c.data(), ret, s_n, discount); });
  ++env_steps_;
}

torch::Tensor DheaMecdLearner::allManeuvers(ExpertsImpl& experts, const torch::Tensor& z,
                                            const torch::Tensor& c, torch::Tensor* alpha) const {
  return params_.flag("param_masking") ? experts.maskedQ(z, c, alpha) : experts.forward(z, c, alpha);
}

torch::Tensor DheaMecdLearner::taken(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                                     const torch::Tensor& d, torch::Tensor* alpha) const {
  // One pass: with masking, row j sees only c_{d_j}, which is what Q(z_j, d_j, .) depends on.
  const torch::Tensor input = params_.flag("param_masking") ? learning::maskParameters(c, d) : c;
  return experts.forward(z, input, alpha).gather(1, d.unsqueeze(1)).squeeze(1);
}

torch::Tensor DheaMecdLearner::actorObjective(const torch::Tensor& z, const torch::Tensor& c,
                                              const torch::Tensor& d) {
  // Eq. 35 averages Q_final(z_j, d_j, c) over the batch with the replayed d_j; P-DQN sums over every d,
  // so each maneuver's parameter learns from the whole batch, not the fifth that chose it.
  if (params_.text("actor_objective") == "all_actions") return allManeuvers(*experts_, z, c).sum(1).mean();
  return taken(*experts_, z, c, d).mean();
}

torch::Tensor DheaMecdLearner::tdTarget(const torch::Tensor& s2, const torch::Tensor& r,
                                        const torch::Tensor& discount) {
  torch::Tensor y;
  {
    c10::InferenceMode guard;  // cheaper than NoGradGuard: no autograd bookkeeping at all
    const torch::Tensor z2 = target_encoder_(s2);
    const torch::Tensor q2 = allManeuvers(*target_experts_, z2, target_actor_(z2).clamp(-1.0, 1.0));
    y = r + discount * std::get<0>(q2.max(1));  // discount = gamma^n, 0 after a terminal state
  }
  return y.clone();  // a normal tensor again, usable in the autograd graph of the update
}

int DheaMecdLearner::update() {
  if (!training_ || static_cast<long>(replay_->size()) < params_.integer("warmup_steps") ||
      env_steps_ % params_.integer("update_every") != 0)
    return 0;
  const int64_t B = params_.integer("batch_size");
  const int64_t S = net_.observationDim();
  const double beta = std::min(
      1.0, params_.real("per_beta") + (1.0 - params_.real("per_beta")) * static_cast<double>(updates_) /
                                          static_cast<double>(params_.integer("per_beta_steps")));
  const learning::ReplayBatch b = replay_->sample(static_cast<std::size_t>(B), beta);
  const torch::Tensor s = learning::rows(b.obs, B, S), s2 = learning::rows(b.next_obs, B, S);
  const torch::Tensor c = learning::rows(b.action_params, B, kActionParams);
  const torch::Tensor r = learning::rows(b.reward, B, 1).squeeze(1),
                      discount = learning::rows(b.discount, B, 1).squeeze(1);
  const torch::Tensor w = learning::rows(b.weights, B, 1).squeeze(1);
  const torch::Tensor d =
      torch::from_blob(const_cast<int64_t*>(b.discrete.data()), {B}, torch::kInt64).clone();

  // TD target with the target networks (Eq. 32). It reads only the target networks, so with two
  // threads it runs on the inter-op pool beside the online forward pass below (same ops, same
  // results: neither side draws random numbers that the other does).
  std::promise<torch::Tensor> target_promise;
  std::future<torch::Tensor> target = target_promise.get_future();
  const auto target_pass = [&] {
    try {
      target_promise.set_value(tdTarget(s2, r, discount));
    } catch (...) {
      target_promise.set_exception(std::current_exception());
    }
  };
  if (params_.integer("threads") > 1)
    at::launch(target_pass);
  else
    target_pass();
  // Expert (critic) update: weighted MSE (Eq. 33); gradients reach only selected experts (Eq. 34).
  encoder_->train();
  experts_->train();
  actor_->train();
  const torch::Tensor z = encoder_(s);
  torch::Tensor alpha;
  const torch::Tensor q = taken(*experts_, z, c, d, &alpha);
  const torch::Tensor td = target.get() - q;
  const torch::Tensor q_loss = (w * td.pow(2)).mean();
  // Load balancing (Shazeer et al. 2017; the paper is silent): the squared coefficient of variation of
  // each expert's total gate weight over the batch keeps the router from collapsing onto one expert.
  torch::Tensor loss = q_loss;
  if (net_.experts > 1 && params_.real("balance_weight") > 0) {
    const torch::Tensor importance = alpha.sum(0);
    loss = loss + params_.real("balance_weight") * importance.var(false) / (importance.mean().pow(2) + 1e-9);
  }
  critic_params_.zeroGrad();
  loss.backward();
  // Clipping, Adam and the soft target update (tau) in one pass over the parameters (FlatAdam).
  const double clip = params_.real("grad_clip"), tau = params_.real("tau");
  const std::string& target_mode = params_.text("target_update");
  const bool soft = target_mode != "hard";
  critic_opt_->step(clip > 0 ? learning::FlatAdam::clipScale(critic_params_.grad(), clip) : 1.0,
                    soft ? &target_critic_params_ : nullptr, tau);

  // Continuous action network: deterministic policy gradient through the fixed critic (Eq. 35):
  // dJ/dtheta = dQ/dc * dc/dtheta, with dQ/dc taken at c = mu(z) and pushed back through the actor.
  const torch::Tensor z_fixed = z.detach();
  const torch::Tensor c_mu = actor_(z_fixed);
  torch::Tensor objective, dq_dc;  // the batch mean that the actor maximizes, and its gradient in c
  if (params_.flag("param_masking") && params_.text("actor_objective") == "replay_action") {
    auto [q_mu, dq] = experts_->takenWithParameterGradient(z_fixed, c_mu.detach(), d);
    objective = q_mu.mean();
    dq_dc = dq / static_cast<double>(B);
  } else {
    const torch::Tensor c_leaf = c_mu.detach().requires_grad_(true);
    objective = actorObjective(z_fixed, c_leaf, d);
    dq_dc = torch::autograd::grad({objective}, {c_leaf})[0];
  }
  actor_params_.zeroGrad();
  // The gradient of the actor loss (-objective) at c; bounded by inverting gradients unless tanh is.
  c_mu.backward(net_.tanh_actor ? -dq_dc : learning::invertedGradient(dq_dc, c_mu));
  const torch::Tensor actor_loss = -objective;
  actor_opt_->step(clip > 0 ? learning::FlatAdam::clipScale(actor_params_.grad(), clip) : 1.0,
                   soft ? &target_actor_params_ : nullptr, tau);

  const double ql = q_loss.item<double>(), al = actor_loss.item<double>();
  if (!std::isfinite(ql) || !std::isfinite(al))
    throw std::runtime_error("dhea_mecd: non-finite loss at update " + std::to_string(updates_) +
                             " (q_loss " + std::to_string(ql) + ", actor_loss " + std::to_string(al) + ")");
  ++updates_;
  if (soft) {  // the parameters followed in the optimizer steps; the BatchNorm statistics follow here
    copyFloatingBuffers(*target_encoder_, *encoder_);
    copyFloatingBuffers(*target_experts_, *experts_);
  }
  if (target_mode != "soft" && updates_ % params_.integer("target_update_interval") == 0) hardUpdateTargets();

  // New priorities from the TD errors (Eq. 31).
  const torch::Tensor abs_td = td.detach().abs().contiguous();
  std::vector<float> td_errors(abs_td.data_ptr<float>(), abs_td.data_ptr<float>() + B);
  replay_->updatePriorities(b.indices, td_errors);

  sum_q_loss_ += ql;
  sum_actor_loss_ += al;
  sum_q_ += q.detach().mean().item<double>();
  ++episode_updates_;
  return 1;
}

LearnerStats DheaMecdLearner::episodeStats() {
  LearnerStats s;
  const double u = std::max<long>(1, episode_updates_);
  s["epsilon"] = epsilon();
  s["q_loss"] = sum_q_loss_ / u;
  s["actor_loss"] = sum_actor_loss_ / u;
  s["mean_q"] = sum_q_ / u;
  s["updates"] = static_cast<double>(episode_updates_);
  s["gate_entropy"] = sum_entropy_ / static_cast<double>(std::max<long>(1, episode_acts_));
  for (int i = 0; i < net_.experts; ++i)
    s["expert_" + std::to_string(i)] = static_cast<double>(expert_counts_[static_cast<std::size_t>(i)]) /
                                       static_cast<double>(std::max<long>(1, episode_acts_));
  return s;
}

std::vector<std::pair<std::string, torch::nn::Module*>> DheaMecdLearner::namedModules() const {
  // ptr() hands out the modules themselves; save() only reads them.
  return {{"encoder", encoder_.ptr().get()},           {"actor", actor_.ptr().get()},
          {"experts", experts_.ptr().get()},           {"target_encoder", target_encoder_.ptr().get()},
          {"target_actor", target_actor_.ptr().get()}, {"target_experts", target_experts_.ptr().get()}};
}

void DheaMecdLearner::save(const std::string& dir) const {
  learning::ensureFinite("dhea_mecd", namedModules());
  fs::create_directories(dir);
  learning::saveNetworks(dir + "/networks.pt", namedModules());
  critic_opt_->save(dir + "/critic_adam.pt");
  actor_opt_->save(dir + "/actor_adam.pt");
  replay_->save(dir + "/replay.bin");
  learning::saveTorchGenerator(dir + "/torch_rng.pt");
  nlohmann::json state = {{"env_steps", env_steps_},
                          {"updates", updates_},
                          {"rng", rng_.serialize()},
                          {"params", params_.values()}};
  std::ofstream(dir + "/learner.json") << state.dump(2) << "\n";
}

void DheaMecdLearner::load(const std::string& dir) {
  // Checked before anything is read, so a refused checkpoint leaves the learner as it was.
  if (!fs::exists(dir + "/critic_adam.pt"))
    throw std::runtime_error(dir +
                             ": no critic_adam.pt (a checkpoint of an auvlab before the fused Adam "
                             "optimizer; retrain)");
  learning::loadNetworks(dir + "/networks.pt", namedModules());
  // Module::load() replaced the parameters' storage: point them at the flat buffers again.
  for (auto* flat : {&critic_params_, &actor_params_, &target_critic_params_, &target_actor_params_})
    flat->rebind();
  critic_opt_->load(dir + "/critic_adam.pt");
  actor_opt_->load(dir + "/actor_adam.pt");
  replay_->load(dir + "/replay.bin");
  learning::loadTorchGenerator(dir + "/torch_rng.pt");
  std::ifstream in(dir + "/learner.json");
  const nlohmann::json state = nlohmann::json::parse(in);
  env_steps_ = state["env_steps"].get<long>();
  updates_ = state["updates"].get<long>();
  rng_.deserialize(state["rng"].get<std::string>());
}

}  // namespace auvlab::dhea
