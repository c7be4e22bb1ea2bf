#include "dhea_mecd_learner.h"

#include <cmath>
#include <future>

#include "auvlab/plugin_api/registry.h"
#include "encoder_grouping.h"
#include "exploration.h"

namespace auvlab::dhea {

std::vector<ParamDecl> declaredParams(const std::string& alias) {
  for (const DheaPreset& p : presets())
    if (alias == p.alias) return withSearch(declareParams(p.defaults), searchSpace());
  throw ConfigError("dhea_mecd: no preset '" + alias + "'");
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
std::vector<float> toFloats(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}
std::vector<std::string> expertKeys(const DheaParams& p) {
  const long n = p.decision == DecisionKind::Single ? 1 : p.experts;  // ablation: one expert
  std::vector<std::string> keys;
  for (long i = 0; i < n; ++i) keys.push_back("expert_" + std::to_string(i));
  return keys;
}
/// How the actor's step gets dQ/dc (Eq. 35), chosen once: forward mode with masking and zero-state
/// GRUs, reverse mode written out for the paper's form (whole c, stored state), else autograd.
ActorGradient actorGradient(const DheaParams& p, bool stored_state) {
  if (p.actor_objective != ActorObjective::ReplayAction) return ActorGradient::Autograd;
  if (p.param_masking && !stored_state) return ActorGradient::ForwardMode;
  if (!p.param_masking && stored_state) return ActorGradient::ReverseMode;
  return ActorGradient::Autograd;
}
std::vector<std::string> statKeys(const DheaParams& p) {
  std::vector<std::string> keys = {"q_loss", "actor_loss", "mean_q", "gate_entropy"};
  const std::vector<std::string> experts = expertKeys(p);
  keys.insert(keys.end(), experts.begin(), experts.end());
  return keys;
}
}  // namespace

DheaMecdLearner::DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias)
    : DheaMecdLearner(layout, given, std::move(alias), readParams<DheaParams>(given)) {}

DheaMecdLearner::DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias,
                                 const DheaParams& p)
    : TorchLearner(std::move(alias), layout, given, p.seed, p.threads, statKeys(p)),
      params_(p),
      expert_keys_(expertKeys(p)) {
  EncoderGrouping grouping = encoderGrouping(layout, p.space_group);
  net_.group_sizes = grouping.sizes;
  net_.input_order = std::move(grouping.order);
  const bool single = p.decision == DecisionKind::Single;  // ablation: one expert, no gating
  net_.experts = single ? 1 : static_cast<int>(p.experts);
  net_.top_k = single ? 1 : static_cast<int>(std::min(p.top_k, p.experts));
  net_.flat_encoder = p.encoder == EncoderKind::Flat;
  net_.zero_bias_init = p.bias_init == BiasInit::Zero;
  net_.centered_input = p.encoder_input == EncoderInput::Centered;
  net_.encoder_width = static_cast<int>(p.encoder_width);
  net_.token_dim = static_cast<int>(p.token_dim);
  net_.z_dim = static_cast<int>(p.z_dim);
  net_.expert_hidden = static_cast<int>(p.expert_hidden);
  net_.dropout = p.dropout;
  net_.tanh_actor = p.actor_output == ActorOutput::Tanh;
  net_.actor_reads_observation = p.actor_input == ActorInput::Observation;
  net_.stored_state = p.recurrent_state == RecurrentState::Stored;
  net_.normalized_gate = p.gate_score == GateScore::Normalized;
  net_.discrete_actions = p.hold_maneuver ? kManeuvers : kManeuvers - 1;
  if (net_.token_dim % net_.heads != 0)
    throw ConfigError("dhea_mecd: token_dim " + std::to_string(net_.token_dim) +
                      " must be divisible by 6 heads");
  {
    // The networks initialize from the learner's seed (torch's default generator, seeded here); the
    // learner's own generator, a copy of that stream, serves dropout and is saved with it.
    learning::SeededInit init(static_cast<std::uint64_t>(p.seed));
    encoder_ = makeEncoder(net_);
    actor_ = Actor(net_);
    experts_ = Experts(net_);
    target_encoder_ = makeEncoder(net_);
    target_actor_ = Actor(net_);
    target_experts_ = Experts(net_);
    generator_ = init.continuation();
  }
  encoder_->generator = generator_;
  addModule("encoder", *encoder_);
  addModule("actor", *actor_);
  addModule("experts", *experts_);
  addModule("target_encoder", *target_encoder_);
  addModule("target_actor", *target_actor_);
  addModule("target_experts", *target_experts_);
  critic_params_ = learning::FlatParameters(concat(encoder_->parameters(), experts_->parameters()));
  actor_params_ = learning::FlatParameters(actor_->parameters());
  target_critic_params_ =
      learning::FlatParameters(concat(target_encoder_->parameters(), target_experts_->parameters()));
  target_actor_params_ = learning::FlatParameters(target_actor_->parameters());
  hardUpdateTargets();
  target_encoder_->eval();
  target_actor_->eval();
  target_experts_->eval();
  critic_opt_ = std::make_unique<learning::FlatAdam>(critic_params_, p.lr_experts);
  // The encoder's parameters come first in the critic's flat buffer.
  int64_t encoder_elements = 0;
  for (const auto& t : encoder_->parameters()) encoder_elements += t.numel();
  critic_opt_->setLeadingLearningRate(encoder_elements, p.lr_experts * p.encoder_lr_scale);
  actor_opt_ = std::make_unique<learning::FlatAdam>(actor_params_, p.lr_actor);
  addOptimizer("critic_adam", *critic_opt_);
  addOptimizer("actor_adam", *actor_opt_);
  addCounter("episodes", episodes_);
  replay_ = std::make_unique<learning::PrioritizedReplay>(
      static_cast<std::size_t>(p.buffer_size), layout.dim(), kActionParams, p.per_alpha,
      Rng::derive(static_cast<std::uint64_t>(p.seed), "replay"), stateDim());
  n_step_ = std::make_unique<learning::NStepAccumulator>(static_cast<int>(p.n_step), p.gamma);
  actor_gradient_ = actorGradient(p, net_.stored_state);
  reseedExploration("explore");  // the stream's name before the shared base: seeded runs are unchanged
  resetState();
}

void DheaMecdLearner::applyComputeSettings() const {
  // Splitting single ops of a batch-64 network over threads cost more than it saved (measured:
  // 13 ms per update on two intra-op threads, 9.6 ms on one); a second thread runs the target pass.
  learning::setComputeThreads(1);
  at::globalContext().setFlushDenormal(true);
}

int DheaMecdLearner::stateDim() const {
  return net_.stored_state ? net_.actor_hidden + net_.experts * net_.expert_hidden : 0;
}

void DheaMecdLearner::resetState() {
  if (!net_.stored_state) return;
  h_actor_ = torch::zeros({1, net_.actor_hidden});
  h_experts_ = torch::zeros({net_.experts, 1, net_.expert_hidden});
  state_before_ = flatState();
}

std::vector<float> DheaMecdLearner::flatState() const {
  std::vector<float> v = toFloats(h_actor_), e = toFloats(h_experts_);
  v.insert(v.end(), e.begin(), e.end());
  return v;
}

DheaMecdLearner::BatchState DheaMecdLearner::batchState(const std::vector<float>& flat, int64_t B) const {
  if (!net_.stored_state) return {};
  const torch::Tensor x = learning::rows(flat, B, stateDim());
  const int64_t Ha = net_.actor_hidden, N = net_.experts, H = net_.expert_hidden;
  return {x.narrow(1, 0, Ha).contiguous(),
          x.narrow(1, Ha, N * H).reshape({B, N, H}).permute({1, 0, 2}).contiguous()};
}

void DheaMecdLearner::hardUpdateTargets() {
  target_critic_params_.copyFrom(critic_params_);
  target_actor_params_.copyFrom(actor_params_);
  copyFloatingBuffers(*target_encoder_, *encoder_);
  copyFloatingBuffers(*target_experts_, *experts_);
}

double DheaMecdLearner::epsilon() const {
  const long n = params_.epsilon_unit == EpsilonUnit::Episode ? episodes_ : env_steps_;
  return learning::EpsilonSchedule{params_.epsilon_start, params_.epsilon_decay, params_.epsilon_min}.at(n);
}

void DheaMecdLearner::beginEpisode(std::uint64_t seed) {
  TorchLearner::beginEpisode(seed);
  resetState();  // Eq. 24 and 28: h starts from zero at each episode
  episode_updates_ = 0;
}

DheaMecdLearner::Decision DheaMecdLearner::decide(std::span<const double> obs) {
  c10::InferenceMode guard;
  encoder_->eval();
  actor_->eval();
  experts_->eval();
  std::vector<float> f(obs.begin(), obs.end());
  const torch::Tensor s = torch::from_blob(f.data(), {1, static_cast<int64_t>(f.size())}, torch::kFloat32);
  Decision out;
  out.z = encoder_->forward(s);
  const torch::Tensor c = actor_(actorInput(out.z, s), h_actor_, &out.h_actor);  // Eq. 24-25
  const ExpertState state{h_experts_};
  out.q = allManeuvers(*experts_, out.z, c, &out.alpha, net_.stored_state ? &state : nullptr);
  out.action.d = static_cast<int>(out.q.argmax(1).item<int64_t>());  // Eq. 29-30
  const auto acc = c.accessor<float, 2>();
  for (int k = 0; k < kActionParams; ++k)
    out.action.c[static_cast<std::size_t>(k)] = std::clamp(static_cast<double>(acc[0][k]), -1.0, 1.0);
  return out;
}

HybridAction DheaMecdLearner::greedy(const std::vector<double>& obs, torch::Tensor* alpha_out) {
  Decision decision = decide(obs);
  if (alpha_out) *alpha_out = decision.alpha;
  return decision.action;
}

void DheaMecdLearner::advanceState(const Decision& decision, const HybridAction& executed) {
  // h_t of the actor depends on z_t only; the experts' GRUs read [z_t; c_t], so their h_t is computed
  // for the action executed (after exploration), from that maneuver's pass when masking.
  if (!net_.stored_state) return;
  c10::InferenceMode guard;
  std::array<float, kActionParams> c{};
  for (int k = 0; k < kActionParams; ++k)
    c[static_cast<std::size_t>(k)] = static_cast<float>(executed.c[static_cast<std::size_t>(k)]);
  const torch::Tensor c_t = torch::from_blob(c.data(), {1, kActionParams}, torch::kFloat32);
  torch::Tensor h_next;
  if (params_.param_masking) {
    const ExpertState state{h_experts_, &h_next};
    experts_->maskedExpertValues(decision.z, c_t, &state);
    h_next = h_next.select(1, executed.d);
  } else {
    h_next = experts_->nextState(decision.z, c_t, h_experts_);
  }
  state_before_ = flatState();
  h_actor_ = decision.h_actor.clone();
  h_experts_ = h_next.clone();
}

std::vector<double> DheaMecdLearner::qValues(const std::vector<double>& obs) {
  // The decision already evaluated Q for every maneuver (Eq. 29); no second pass.
  const torch::Tensor q = decide(obs).q.contiguous();
  return {q.data_ptr<float>(), q.data_ptr<float>() + q.numel()};
}

double DheaMecdLearner::tdTarget(const std::vector<double>& next_obs, double reward, double discount) {
  std::vector<float> f(next_obs.begin(), next_obs.end());
  const torch::Tensor s2 = torch::from_blob(f.data(), {1, static_cast<int64_t>(f.size())}, torch::kFloat32);
  const BatchState zero = net_.stored_state
                              ? batchState(std::vector<float>(static_cast<std::size_t>(stateDim())), 1)
                              : BatchState{};
  return tdTarget(s2, torch::full({1}, reward), torch::full({1}, discount), zero).item<double>();
}

HybridAction DheaMecdLearner::act(std::span<const double> obs) {
  const Decision decision = decide(obs);
  const torch::Tensor& alpha = decision.alpha;
  HybridAction a = decision.action;
  const auto w = alpha.accessor<float, 2>();
  double entropy = 0;
  for (int i = 0; i < net_.experts; ++i) {
    const bool selected = w[0][i] > 0;
    addStat(expert_keys_[static_cast<std::size_t>(i)], selected ? 1.0 : 0.0);
    if (selected) entropy -= w[0][i] * std::log(w[0][i]);
  }
  addStat("gate_entropy", entropy);
  if (training_)
    a = learning::explore(a, rng_, epsilon(), params_.action_noise, net_.discrete_actions,
                          params_.exploration_params == ExplorationParams::Uniform);
  advanceState(decision, a);
  return a;
}

void DheaMecdLearner::observe(const Transition& transition) {
  if (!training_) return;
  if (transition.action.d < 0 || transition.action.d >= net_.discrete_actions)
    throw std::invalid_argument("dhea_mecd: maneuver " + std::to_string(transition.action.d) +
                                " outside this learner's " + std::to_string(net_.discrete_actions) +
                                " (hold_maneuver is " + (params_.hold_maneuver ? "on)" : "off)"));
  // A step-limit end bootstraps from s' (it is not terminal), unless `truncation: terminal`.
  Transition t = transition;
  if (t.truncated && params_.truncation == Truncation::Terminal) t.terminal = true;
  // Stored state: h_{t-1} rides with the step through the n-step accumulator; the state at s_{t+n} is
  // the learner's current one (h_{t+n-1}, advanced when acting).
  const std::vector<float> state_now = net_.stored_state ? flatState() : std::vector<float>();
  n_step_->push(t, std::vector<double>(state_before_.begin(), state_before_.end()),
                [&](const std::vector<double>& s, const HybridAction& a, const std::vector<double>& h,
                    double ret, const std::vector<double>& s_n, double discount, bool overridden) {
                  const std::vector<float> h_in(h.begin(), h.end());
                  replay_->add(s, a.d, a.c.data(), ret, s_n, discount, h_in.empty() ? nullptr : h_in.data(),
                               state_now.empty() ? nullptr : state_now.data(), overridden);
                });
  ++env_steps_;
}

torch::Tensor DheaMecdLearner::allManeuvers(ExpertsImpl& experts, const torch::Tensor& z,
                                            const torch::Tensor& c, torch::Tensor* alpha,
                                            const ExpertState* state) const {
  return params_.param_masking ? experts.maskedQ(z, c, alpha, state) : experts.forward(z, c, alpha, state);
}

torch::Tensor DheaMecdLearner::taken(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                                     const torch::Tensor& d, torch::Tensor* alpha,
                                     const ExpertState* state) const {
  // One pass: with masking, row j sees only c_{d_j}, which is what Q(z_j, d_j, .) depends on.
  const torch::Tensor input = params_.param_masking ? learning::maskParameters(c, d) : c;
  return experts.takenQ(z, input, d, alpha, state);
}

torch::Tensor DheaMecdLearner::actorObjective(const torch::Tensor& z, const torch::Tensor& c,
                                              const torch::Tensor& d, const ExpertState* state) {
  // Eq. 35 averages Q_final(z_j, d_j, c) over the batch with the replayed d_j; P-DQN sums over every d,
  // so each maneuver's parameter learns from the whole batch, not the fifth that chose it.
  if (params_.actor_objective == ActorObjective::AllActions)
    return allManeuvers(*experts_, z, c, nullptr, state).sum(1).mean();
  return taken(*experts_, z, c, d, nullptr, state).mean();
}

torch::Tensor DheaMecdLearner::tdTarget(const torch::Tensor& s2, const torch::Tensor& r,
                                        const torch::Tensor& discount, const BatchState& state) {
  torch::Tensor y;
  {
    c10::InferenceMode guard;  // cheaper than NoGradGuard: no autograd bookkeeping at all
    const torch::Tensor z2 = target_encoder_->forward(s2);
    const ExpertState experts_state{state.experts};
    const torch::Tensor c2 = target_actor_(actorInput(z2, s2), state.actor).clamp(-1.0, 1.0);
    const torch::Tensor q2 =
        allManeuvers(*target_experts_, z2, c2, nullptr, net_.stored_state ? &experts_state : nullptr);
    y = r + discount * std::get<0>(q2.max(1));  // discount = gamma^n, 0 after a terminal state
  }
  return y.clone();  // a normal tensor again, usable in the autograd graph of the update
}

int DheaMecdLearner::update() {
  const int due = training_ ? params_.schedule.due(env_steps_, static_cast<long>(replay_->size())) : 0;
  for (int k = 0; k < due; ++k) gradientStep();
  return due;
}

DheaMecdLearner::Minibatch DheaMecdLearner::sampleMinibatch() {
  const int64_t B = params_.batch_size;
  const int64_t S = net_.observationDim();
  const double beta =
      std::min(1.0, params_.per_beta + (1.0 - params_.per_beta) * static_cast<double>(updates_) /
                                           static_cast<double>(params_.per_beta_steps));
  const learning::ReplayBatch b = replay_->sample(static_cast<std::size_t>(B), beta);
  Minibatch m;
  m.s = learning::rows(b.obs, B, S);
  m.s2 = learning::rows(b.next_obs, B, S);
  m.c = learning::rows(b.action_params, B, kActionParams);
  m.r = learning::rows(b.reward, B, 1).squeeze(1);
  m.discount = learning::rows(b.discount, B, 1).squeeze(1);
  m.w = learning::rows(b.weights, B, 1).squeeze(1);
  m.d = torch::from_blob(const_cast<int64_t*>(b.discrete.data()), {B}, torch::kInt64).clone();
  m.indices = b.indices;
  // Stored state (R2D2): the recurrent state recorded when acting, at s and at s'.
  m.state = batchState(b.state, B);
  m.next_state = batchState(b.next_state, B);
  m.experts_state = ExpertState{m.state.experts};
  return m;
}

void DheaMecdLearner::gradientStep() {
  const Minibatch m = sampleMinibatch();
  // TD target with the target networks (Eq. 32). It reads only the target networks, so with two
  // threads it runs on the inter-op pool beside the online forward pass below (same ops, same
  // results: neither side draws random numbers that the other does).
  std::promise<torch::Tensor> target_promise;
  std::future<torch::Tensor> target = target_promise.get_future();
  const auto target_pass = [&] {
    try {
      target_promise.set_value(tdTarget(m.s2, m.r, m.discount, m.next_state));
    } catch (...) {
      target_promise.set_exception(std::current_exception());
    }
  };
  if (params_.threads > 1)
    at::launch(target_pass);
  else
    target_pass();
  const CriticStep critic = criticStep(m, target);
  const double actor_loss = actorStep(m, critic.z.detach());
  const double q_loss = critic.q_loss.item<double>();
  if (!std::isfinite(q_loss) || !std::isfinite(actor_loss))
    throw std::runtime_error(name_ + ": non-finite loss at update " + std::to_string(updates_) + " (q_loss " +
                             std::to_string(q_loss) + ", actor_loss " + std::to_string(actor_loss) + ")");
  ++updates_;
  if (params_.target_update != TargetUpdate::Hard) {
    // The parameters followed in the optimizer steps; the BatchNorm statistics follow here.
    copyFloatingBuffers(*target_encoder_, *encoder_);
    copyFloatingBuffers(*target_experts_, *experts_);
  }
  if (params_.target_update != TargetUpdate::Soft && updates_ % params_.target_update_interval == 0)
    hardUpdateTargets();

  // New priorities from the TD errors (Eq. 31).
  const torch::Tensor abs_td = critic.td.detach().abs().contiguous();
  std::vector<float> td_errors(abs_td.data_ptr<float>(), abs_td.data_ptr<float>() + abs_td.numel());
  replay_->updatePriorities(m.indices, td_errors);

  addStat("q_loss", q_loss);
  addStat("actor_loss", actor_loss);
  addStat("mean_q", critic.q.detach().mean().item<double>());
  ++episode_updates_;
}

DheaMecdLearner::CriticStep DheaMecdLearner::criticStep(const Minibatch& m,
                                                        std::future<torch::Tensor>& target) {
  // Expert (critic) update: weighted MSE (Eq. 33); gradients reach only selected experts (Eq. 34).
  encoder_->train();
  experts_->train();
  actor_->train();
  CriticStep out;
  out.z = encodeForUpdate(m.s);
  torch::Tensor alpha;
  out.q = taken(*experts_, out.z, m.c, m.d, &alpha, expertsIn(m));
  out.td = target.get() - out.q;
  out.q_loss = (m.w * out.td.pow(2)).mean();
  // Load balancing (Shazeer et al. 2017; the paper is silent): the squared coefficient of variation of
  // each expert's total gate weight over the batch keeps the router from collapsing onto one expert.
  torch::Tensor loss = out.q_loss;
  if (net_.experts > 1 && params_.balance_weight > 0) {
    const torch::Tensor importance = alpha.sum(0);
    loss = loss + params_.balance_weight * importance.var(false) / (importance.mean().pow(2) + 1e-9);
  }
  critic_params_.zeroGrad();
  loss.backward();
  // Clipping, Adam and the soft target update (tau) in one pass over the parameters (FlatAdam).
  stepOptimizer(*critic_opt_, critic_params_, target_critic_params_);
  return out;
}

double DheaMecdLearner::actorStep(const Minibatch& m, const torch::Tensor& z_fixed) {
  // Continuous action network: deterministic policy gradient through the fixed critic (Eq. 35):
  // dJ/dtheta = dQ/dc * dc/dtheta, with dQ/dc taken at c = mu(z) and pushed back through the actor.
  const double B = static_cast<double>(m.d.size(0));
  const torch::Tensor c_mu = actor_(actorInput(z_fixed, m.s), m.state.actor);
  torch::Tensor objective, dq_dc;  // the batch mean that the actor maximizes, and its gradient in c
  switch (actor_gradient_) {
    case ActorGradient::ForwardMode: {
      auto [q_mu, dq] = experts_->takenWithParameterGradient(z_fixed, c_mu.detach(), m.d);
      objective = q_mu.mean();
      dq_dc = dq / B;
      break;
    }
    case ActorGradient::ReverseMode: {  // the paper's Eq. 35
      auto [q_mu, dq] = experts_->takenWithActionGradient(z_fixed, c_mu.detach(), m.d, m.experts_state);
      objective = q_mu.mean();
      dq_dc = dq / B;
      break;
    }
    case ActorGradient::Autograd: {
      const torch::Tensor c_leaf = c_mu.detach().requires_grad_(true);
      objective = actorObjective(z_fixed, c_leaf, m.d, expertsIn(m));
      dq_dc = torch::autograd::grad({objective}, {c_leaf})[0];
      break;
    }
  }
  actor_params_.zeroGrad();
  // The gradient of the actor loss (-objective) at c; bounded by inverting gradients unless tanh is.
  c_mu.backward(net_.tanh_actor ? -dq_dc : learning::invertedGradient(dq_dc, c_mu));
  const torch::Tensor actor_loss = -objective;
  stepOptimizer(*actor_opt_, actor_params_, target_actor_params_);
  return actor_loss.item<double>();
}

void DheaMecdLearner::stepOptimizer(learning::FlatAdam& optimizer, learning::FlatParameters& online,
                                    learning::FlatParameters& target) {
  const double clip = params_.grad_clip;
  const bool soft = params_.target_update != TargetUpdate::Hard;
  optimizer.step(clip > 0 ? learning::FlatAdam::clipScale(online.grad(), clip) : 1.0,
                 soft ? &target : nullptr, params_.tau);
}

torch::Tensor DheaMecdLearner::encodeForUpdate(const torch::Tensor& s) {
  if (params_.encoder_lr_scale > 0) return encoder_->forward(s);
  // A frozen encoder needs no graph: its z enters the critic's loss as a constant.
  torch::NoGradGuard no_grad;
  return encoder_->forward(s);
}

LearnerStats DheaMecdLearner::episodeStats() {
  LearnerStats s = TorchLearner::episodeStats();
  s["epsilon"] = epsilon();
  s["updates"] = static_cast<double>(episode_updates_);
  if (training_) ++episodes_;  // called once per training episode, before its checkpoint
  return s;
}

void DheaMecdLearner::saveExtra(const std::string& dir) const {
  replay_->save(dir + "/replay.bin");
}

void DheaMecdLearner::loadExtra(const std::string& dir) {
  replay_->load(dir + "/replay.bin");
}

void DheaMecdLearner::networksLoaded() {
  for (auto* flat : {&critic_params_, &actor_params_, &target_critic_params_, &target_actor_params_})
    flat->rebind();
}

}  // namespace auvlab::dhea
