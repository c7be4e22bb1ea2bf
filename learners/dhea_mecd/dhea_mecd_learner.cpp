#include "dhea_mecd_learner.h"

#include <cmath>
#include <future>
#include <tuple>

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
/// blended through their flat views (learners/common/flat_parameters.h). The floating buffers of the
/// target modules with the online ones of the same names, listed once (listing them by name took as
/// long as copying them).
std::vector<std::pair<torch::Tensor, torch::Tensor>> floatingBufferPairs(
    std::initializer_list<std::pair<torch::nn::Module*, const torch::nn::Module*>> modules) {
  std::vector<std::pair<torch::Tensor, torch::Tensor>> pairs;
  for (const auto& [to, from] : modules) {
    auto dst_b = to->named_buffers(), src_b = from->named_buffers();
    for (auto& b : dst_b)
      if (b.value().is_floating_point()) pairs.emplace_back(b.value(), src_b[b.key()]);
  }
  return pairs;
}
void copyFloatingBuffers(const std::vector<std::pair<torch::Tensor, torch::Tensor>>& pairs) {
  torch::NoGradGuard guard;
  for (const auto& [to, from] : pairs) to.copy_(from);
}
std::vector<torch::Tensor> concat(std::vector<torch::Tensor> a, const std::vector<torch::Tensor>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
std::vector<std::string> expertKeys(const DheaParams& p) {
  const long n = p.decision == DecisionKind::Single ? 1 : p.experts;  // ablation: one expert
  std::vector<std::string> keys;
  for (long i = 0; i < n; ++i) keys.push_back("expert_" + std::to_string(i));
  return keys;
}
std::vector<std::string> statKeys(const DheaParams& p) {
  std::vector<std::string> keys = {"q_loss", "actor_loss", "mean_q", "gate_entropy"};
  const std::vector<std::string> experts = expertKeys(p);
  keys.insert(keys.end(), experts.begin(), experts.end());
  return keys;
}
/// The networks' configuration from the parameters and the observation's layout.
NetworkConfig networkConfig(const ObservationLayout& layout, const DheaParams& p) {
  NetworkConfig net;
  EncoderGrouping grouping = encoderGrouping(layout, p.space_group);
  net.group_sizes = grouping.sizes;
  net.input_order = std::move(grouping.order);
  const bool single = p.decision == DecisionKind::Single;  // ablation: one expert, no gating
  net.experts = single ? 1 : static_cast<int>(p.experts);
  net.top_k = single ? 1 : static_cast<int>(std::min(p.top_k, p.experts));
  net.flat_encoder = p.encoder == EncoderKind::Flat;
  net.zero_bias_init = p.bias_init == BiasInit::Zero;
  net.centered_input = p.encoder_input == EncoderInput::Centered;
  net.encoder_width = static_cast<int>(p.encoder_width);
  net.token_dim = static_cast<int>(p.token_dim);
  net.z_dim = static_cast<int>(p.z_dim);
  net.expert_hidden = static_cast<int>(p.expert_hidden);
  net.dropout = p.dropout;
  net.tanh_actor = p.actor_output == ActorOutput::Tanh;
  net.actor_reads_observation = p.actor_input == ActorInput::Observation;
  net.stored_state = p.recurrent_state == RecurrentState::Stored;
  net.normalized_gate = p.gate_score == GateScore::Normalized;
  net.discrete_actions = p.hold_maneuver ? kManeuvers : kManeuvers - 1;
  if (net.token_dim % net.heads != 0)
    throw ConfigError("dhea_mecd: token_dim " + std::to_string(net.token_dim) +
                      " must be divisible by 6 heads");
  return net;
}
/// The shared base's replay parameters from DHEA-MECD's own.
learning::ReplayParams replayParams(const DheaParams& p) {
  return {p.buffer_size, p.batch_size, p.n_step, p.per_alpha, p.tau, p.schedule};
}
/// The actor loss's gradient at c (Eq. 35): through tanh's bound, -dQ/dc; unbounded, inverting gradients.
torch::Tensor throughTanh(const torch::Tensor& dq_dc, const torch::Tensor& /*c*/) {
  return -dq_dc;
}
torch::Tensor invertingGradients(const torch::Tensor& dq_dc, const torch::Tensor& c) {
  return learning::invertedGradient(dq_dc, c);
}
/// The replayed rows' c as Q reads it without masking: whole.
torch::Tensor wholeParameters(const torch::Tensor& c, const torch::Tensor& /*d*/) {
  return c;
}
/// What the actor reads: the embedding z (Eq. 24), or the observation s.
const torch::Tensor& readEmbedding(const torch::Tensor& z, const torch::Tensor& /*s*/) {
  return z;
}
const torch::Tensor& readObservation(const torch::Tensor& /*z*/, const torch::Tensor& s) {
  return s;
}
/// An exploratory step's c: uniform in [-1, 1]^4, or the actor's (learners/common/exploration.h).
HybridAction exploreUniformly(HybridAction greedy, Rng& rng, double epsilon, double noise, int maneuvers) {
  return learning::explore(greedy, rng, epsilon, noise, maneuvers, true);
}
HybridAction exploreAroundActor(HybridAction greedy, Rng& rng, double epsilon, double noise, int maneuvers) {
  return learning::explore(greedy, rng, epsilon, noise, maneuvers, false);
}
/// A step-limit end bootstraps from s' (it is not terminal), or is stored as terminal.
void bootstrapAtStepLimit(Transition& /*t*/) {}
void terminalAtStepLimit(Transition& t) {
  if (t.truncated) t.terminal = true;
}
/// The critic's loss, Eq. 33's mean(w td^2) with td = y - q, and its backward from the taken Q down to the
/// online networks' .grad (`balance_weight`: plus the load-balancing term, Shazeer et al. 2017; the
/// paper is silent: the squared coefficient of variation of each expert's total gate weight over the
/// batch keeps the router from collapsing onto one expert). Returns {td, Eq. 33's loss}.
std::pair<torch::Tensor, torch::Tensor> tdLossStep(const torch::Tensor& y, const torch::Tensor& q,
                                                   const torch::Tensor& w, const torch::Tensor& /*alpha*/,
                                                   double /*weight*/) {
  std::pair<torch::Tensor, torch::Tensor> out;
  {
    torch::NoGradGuard no_grad;
    out.first = y - q;
    out.second = (w * out.first.pow(2)).mean();
  }
  // The loss's own backward written out (learning::tdLossGradient), not recorded: dL/dq enters the
  // experts' and the encoder's nodes directly.
  q.backward(learning::tdLossGradient(out.first, w));
  return out;
}
std::pair<torch::Tensor, torch::Tensor> tdLossBalancedStep(const torch::Tensor& y, const torch::Tensor& q,
                                                           const torch::Tensor& w, const torch::Tensor& alpha,
                                                           double weight) {
  const torch::Tensor td = y - q, q_loss = (w * td.pow(2)).mean();
  const torch::Tensor importance = alpha.sum(0);
  (q_loss + weight * importance.var(false) / (importance.mean().pow(2) + 1e-9)).backward();
  return {td, q_loss};
}
/// The online encoder's z for an update: with the graph when the encoder learns; a frozen encoder needs
/// none, its z enters the critic's loss as a constant.
torch::Tensor learningEncoder(EncoderImpl& encoder, const torch::Tensor& s) {
  return encoder.forward(s);
}
torch::Tensor frozenEncoder(EncoderImpl& encoder, const torch::Tensor& s) {
  torch::NoGradGuard no_grad;
  return encoder.forward(s);
}
}  // namespace

DheaMecdLearner::DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias)
    : DheaMecdLearner(layout, given, std::move(alias), readParams<DheaParams>(given)) {}

DheaMecdLearner::DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias,
                                 const DheaParams& p)
    : DheaMecdLearner(layout, given, std::move(alias), p, networkConfig(layout, p)) {}

DheaMecdLearner::DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias,
                                 const DheaParams& p, NetworkConfig net)
    // The replay's stream keeps its name from before the shared base: seeded runs are unchanged.
    : ReplayLearner(std::move(alias), layout, given, p.seed, p.threads, p.gamma, replayParams(p), statKeys(p),
                    {kActionParams, storedStateDim(net), "replay"}),
      params_(p),
      net_(std::move(net)),
      expert_keys_(expertKeys(p)) {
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
  listFollowedBuffers();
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
  // Each switch picks its implementation here, once.
  state_ = makeStateStore(net_, p.param_masking);
  every_maneuver_q_ = p.param_masking ? &ExpertsImpl::maskedQ : &ExpertsImpl::forward;
  taken_parameters_ = p.param_masking ? learning::maskParameters : wholeParameters;
  actor_input_ = net_.actor_reads_observation ? readObservation : readEmbedding;
  objective_gradient_ = objectiveGradient(p, net_.stored_state);
  actor_objective_ = p.actor_objective == ActorObjective::AllActions
                         ? &DheaMecdLearner::everyManeuverObjective
                         : &DheaMecdLearner::replayedObjective;
  actor_loss_gradient_ = net_.tanh_actor ? throughTanh : invertingGradients;
  const bool blend = p.target_update != TargetUpdate::Hard;
  critic_blend_ = blend ? &target_critic_params_ : nullptr;
  actor_blend_ = blend ? &target_actor_params_ : nullptr;
  follow_targets_ = p.target_update == TargetUpdate::Soft   ? &DheaMecdLearner::followSoft
                    : p.target_update == TargetUpdate::Hard ? &DheaMecdLearner::followHard
                                                            : &DheaMecdLearner::followBoth;
  explore_ = p.exploration_params == ExplorationParams::Uniform ? exploreUniformly : exploreAroundActor;
  epsilon_count_ =
      p.epsilon_unit == EpsilonUnit::Episode ? &DheaMecdLearner::episodes_ : &DheaMecdLearner::env_steps_;
  at_step_limit_ = p.truncation == Truncation::Terminal ? terminalAtStepLimit : bootstrapAtStepLimit;
  critic_loss_ = net_.experts > 1 && p.balance_weight > 0 ? tdLossBalancedStep : tdLossStep;
  encode_for_update_ = p.encoder_lr_scale > 0 ? learningEncoder : frozenEncoder;
  reseedExploration("explore");  // the stream's name before the shared base: seeded runs are unchanged
}

void DheaMecdLearner::applyComputeSettings() const {
  // Splitting single ops of a batch-64 network over threads cost more than it saved (measured:
  // 13 ms per update on two intra-op threads, 9.6 ms on one); a second thread runs the target pass.
  learning::setComputeThreads(1);
  at::globalContext().setFlushDenormal(true);
}

int DheaMecdLearner::stateDim() const {
  return state_->dim();
}

void DheaMecdLearner::resetState() {
  state_->reset();
}

void DheaMecdLearner::hardUpdateTargets() {
  target_critic_params_.copyFrom(critic_params_);
  target_actor_params_.copyFrom(actor_params_);
  copyFloatingBuffers(followed_buffers_);
}

void DheaMecdLearner::listFollowedBuffers() {
  followed_buffers_ =
      floatingBufferPairs({{target_encoder_.get(), encoder_.get()}, {target_experts_.get(), experts_.get()}});
}

double DheaMecdLearner::epsilon() const {
  return learning::EpsilonSchedule{params_.epsilon_start, params_.epsilon_decay, params_.epsilon_min}.at(
      this->*epsilon_count_);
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
  const torch::Tensor c = actor_(actorInput(out.z, s), state_->actor(), &out.h_actor);  // Eq. 24-25
  out.q = allManeuvers(*experts_, out.z, c, &out.alpha, state_->experts());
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

std::vector<double> DheaMecdLearner::qValues(const std::vector<double>& obs) {
  // The decision already evaluated Q for every maneuver (Eq. 29); no second pass.
  const torch::Tensor q = decide(obs).q.contiguous();
  return {q.data_ptr<float>(), q.data_ptr<float>() + q.numel()};
}

double DheaMecdLearner::tdTarget(const std::vector<double>& next_obs, double reward, double discount) {
  std::vector<float> f(next_obs.begin(), next_obs.end());
  const torch::Tensor s2 = torch::from_blob(f.data(), {1, static_cast<int64_t>(f.size())}, torch::kFloat32);
  return tdTarget(s2, torch::full({1}, reward), torch::full({1}, discount), state_->zeros(1)).item<double>();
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
  if (training_) a = explore_(a, rng_, epsilon(), params_.action_noise, net_.discrete_actions);
  state_->advance(*experts_, decision.z, decision.h_actor, a);  // h_t (zero-state: nothing)
  return a;
}

void DheaMecdLearner::observe(const Transition& transition) {
  if (!training_) return;
  if (transition.action.d < 0 || transition.action.d >= net_.discrete_actions)
    throw std::invalid_argument("dhea_mecd: maneuver " + std::to_string(transition.action.d) +
                                " outside this learner's " + std::to_string(net_.discrete_actions) +
                                " (hold_maneuver is " + (params_.hold_maneuver ? "on)" : "off)"));
  Transition t = transition;
  at_step_limit_(t);  // `truncation`
  // With stored state, h_{t-1} (stateBefore) rides with the step through the n-step accumulator; the
  // state at s_{t+n} is the learner's current one (stateNow: h_{t+n-1}, advanced when acting).
  ReplayLearner::observe(t);
}

torch::Tensor DheaMecdLearner::allManeuvers(ExpertsImpl& experts, const torch::Tensor& z,
                                            const torch::Tensor& c, torch::Tensor* alpha,
                                            const ExpertState* state) const {
  return (experts.*every_maneuver_q_)(z, c, alpha, state);
}

torch::Tensor DheaMecdLearner::taken(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                                     const torch::Tensor& d, torch::Tensor* alpha,
                                     const ExpertState* state) const {
  // One pass: with masking, row j sees only c_{d_j}, which is what Q(z_j, d_j, .) depends on.
  return experts.takenQ(z, taken_parameters_(c, d), d, alpha, state);
}

torch::Tensor DheaMecdLearner::replayedObjective(const torch::Tensor& z, const torch::Tensor& c,
                                                 const torch::Tensor& d, const ExpertState* state) {
  return taken(*experts_, z, c, d, nullptr, state).mean();  // Eq. 35: the batch mean of Q_final(z_j, d_j, c)
}

torch::Tensor DheaMecdLearner::everyManeuverObjective(const torch::Tensor& z, const torch::Tensor& c,
                                                      const torch::Tensor& /*d*/, const ExpertState* state) {
  // P-DQN sums over every d, so each maneuver's parameter learns from the whole batch, not the fifth
  // that chose it.
  return allManeuvers(*experts_, z, c, nullptr, state).sum(1).mean();
}

torch::Tensor DheaMecdLearner::tdTarget(const torch::Tensor& s2, const torch::Tensor& r,
                                        const torch::Tensor& discount, const BatchState& state) {
  torch::Tensor y;
  {
    c10::InferenceMode guard;  // cheaper than NoGradGuard: no autograd bookkeeping at all
    const torch::Tensor z2 = target_encoder_->forward(s2);
    const ExpertState experts_state{state.experts};
    const torch::Tensor c2 = target_actor_(actorInput(z2, s2), state.actor).clamp(-1.0, 1.0);
    const torch::Tensor q2 = allManeuvers(*target_experts_, z2, c2, nullptr, state_->experts(experts_state));
    y = r + discount * std::get<0>(q2.max(1));  // discount = gamma^n, 0 after a terminal state
  }
  return y.clone();  // a normal tensor again, usable in the autograd graph of the update
}

DheaMecdLearner::Minibatch DheaMecdLearner::sampleMinibatch() {
  const double beta =
      std::min(1.0, params_.per_beta + (1.0 - params_.per_beta) * static_cast<double>(updates_) /
                                           static_cast<double>(params_.per_beta_steps));
  Minibatch m;
  static_cast<learning::TensorBatch&>(m) = sample(beta);
  // Stored state (R2D2): the recurrent state recorded when acting, at s and at s' (zero-state: none).
  const int64_t B = params_.batch_size;
  m.state = state_->batch(m.h, B);
  m.next_state = state_->batch(m.h2, B);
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
  (this->*follow_targets_)(updates_ + 1);  // the base counts this update when it returns
  reprioritize(m, critic.td);              // new priorities from the TD errors (Eq. 31)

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
  out.z = encode_for_update_(*encoder_, m.s);
  torch::Tensor alpha;
  out.q = taken(*experts_, out.z, m.a, m.d, &alpha, expertsIn(m));
  critic_params_.zeroGrad();
  std::tie(out.td, out.q_loss) = critic_loss_(target.get(), out.q, m.weights, alpha, params_.balance_weight);
  // Clipping, Adam and the soft target update (tau) in one pass over the parameters (FlatAdam).
  stepOptimizer(*critic_opt_, critic_params_, critic_blend_);
  return out;
}

double DheaMecdLearner::actorStep(const Minibatch& m, const torch::Tensor& z_fixed) {
  // Continuous action network: deterministic policy gradient through the fixed critic (Eq. 35):
  // dJ/dtheta = dQ/dc * dc/dtheta, with dQ/dc taken at c = mu(z) and pushed back through the actor.
  const torch::Tensor c_mu = actor_(actorInput(z_fixed, m.s), m.state.actor);
  // The batch mean that the actor maximizes, and its gradient in c.
  const auto [objective, dq_dc] = (this->*objective_gradient_)(m, z_fixed, c_mu.detach());
  actor_params_.zeroGrad();
  // The gradient of the actor loss (-objective) at c; bounded by inverting gradients unless tanh is.
  c_mu.backward(actor_loss_gradient_(dq_dc, c_mu));
  const torch::Tensor actor_loss = -objective;
  stepOptimizer(*actor_opt_, actor_params_, actor_blend_);
  return actor_loss.item<double>();
}

/// How the actor's step gets dQ/dc (Eq. 35), chosen once: in closed form by forward mode (each
/// maneuver's Q sees one parameter, zero state), by the kernels' reverse mode (the paper's Eq. 35 with
/// the stored state), or by autograd (every other combination).
DheaMecdLearner::ObjectiveGradient DheaMecdLearner::objectiveGradient(const DheaParams& p,
                                                                      bool stored_state) {
  if (p.actor_objective != ActorObjective::ReplayAction) return &DheaMecdLearner::autogradGradient;
  if (p.param_masking && !stored_state) return &DheaMecdLearner::forwardModeGradient;
  if (!p.param_masking && stored_state) return &DheaMecdLearner::reverseModeGradient;
  return &DheaMecdLearner::autogradGradient;
}

std::pair<torch::Tensor, torch::Tensor> DheaMecdLearner::forwardModeGradient(const Minibatch& m,
                                                                             const torch::Tensor& z,
                                                                             const torch::Tensor& c) {
  auto [q_mu, dq] = experts_->takenWithParameterGradient(z, c, m.d);
  return {q_mu.mean(), dq / static_cast<double>(m.d.size(0))};
}

std::pair<torch::Tensor, torch::Tensor> DheaMecdLearner::reverseModeGradient(const Minibatch& m,
                                                                             const torch::Tensor& z,
                                                                             const torch::Tensor& c) {
  auto [q_mu, dq] = experts_->takenWithActionGradient(z, c, m.d, m.experts_state);
  return {q_mu.mean(), dq / static_cast<double>(m.d.size(0))};
}

std::pair<torch::Tensor, torch::Tensor> DheaMecdLearner::autogradGradient(const Minibatch& m,
                                                                          const torch::Tensor& z,
                                                                          const torch::Tensor& c) {
  const torch::Tensor c_leaf = c.requires_grad_(true);
  torch::Tensor objective = (this->*actor_objective_)(z, c_leaf, m.d, expertsIn(m));
  return {objective, torch::autograd::grad({objective}, {c_leaf})[0]};
}

void DheaMecdLearner::stepOptimizer(learning::FlatAdam& optimizer, learning::FlatParameters& online,
                                    learning::FlatParameters* blend) {
  const double clip = params_.grad_clip;
  optimizer.step(clip > 0 ? learning::FlatAdam::clipScale(online.grad(), clip) : 1.0, blend, params_.tau);
}

void DheaMecdLearner::followSoft(long /*update*/) {
  // The parameters followed in the optimizer steps; the BatchNorm statistics follow here.
  copyFloatingBuffers(followed_buffers_);
}

void DheaMecdLearner::followHard(long update) {
  if (update % params_.target_update_interval == 0) hardUpdateTargets();
}

void DheaMecdLearner::followBoth(long update) {
  followSoft(update);
  followHard(update);
}

LearnerStats DheaMecdLearner::episodeStats() {
  LearnerStats s = TorchLearner::episodeStats();
  s["epsilon"] = epsilon();
  s["updates"] = static_cast<double>(episode_updates_);
  if (training_) ++episodes_;  // called once per training episode, before its checkpoint
  return s;
}

void DheaMecdLearner::networksLoaded() {
  for (auto* flat : {&critic_params_, &actor_params_, &target_critic_params_, &target_actor_params_})
    flat->rebind();
  listFollowedBuffers();
}

}  // namespace auvlab::dhea
