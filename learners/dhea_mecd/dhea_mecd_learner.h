#pragma once
// The DHEA-MECD learner (paper Sec. 5-6, Algorithm 1), registered as the learner plugin under one
// alias per preset (kPresets below): `dhea_mecd_paper`, every element as the paper writes it,
// `dhea_mecd`, the tuned default, and the ablations.
// Both take the paper's Table 1 (5 experts, k = 2, gamma 0.95, batch 64, buffer 200,000, gradient clip
// 1.0, epsilon_0 = 1.0 with decay 0.0002); the paper configuration its learning rates 1e-3, the tuned
// default 3e-4 for the experts and 1e-4 for the actor.
//
// The paper configuration: recurrent GRUs (Eq. 24, 28) whose state is stored with each transition
// (R2D2's stored state, Kapturowski et al. 2019), Eq. 26's gate score as written, four maneuvers, tanh
// actor (Eq. 25), one-step target (Eq. 32), Q over the whole c, soft target updates (Algorithm 1),
// epsilon decaying per training episode.
// The tuned default departs with a switch each (docs/dhea-mecd.md, measured): zero-state GRUs, a
// normalized gate, a hold maneuver, Q seeing only the chosen maneuver's parameter (`param_masking`,
// MP-DQN), an actor bounded by inverting gradients, a 3-step target, epsilon per environment step with
// a floor, an encoder centered and learning at 1/100 of the experts' rate, the experts at 3e-4, the
// space encoder reading the target's bearing only (`space_group`), and MP-DQN's schedule (uniform
// replay, no dropout, actor learning rate 1e-4; soft targets and no balance loss as the paper).
// Open choices are parameters too (exploration's c, tau, PER, step-limit bootstrapping). Parameters
// live in flat buffers (learners/common/flat_parameters.h) so that Adam, clipping and the soft target
// update are one pass over them (learners/common/flat_adam.h).
//
// It shares the off-policy baselines' base (learners/common/replay_learner.h: the replay, n-step
// transitions, the update schedule, priorities and the buffer in the checkpoint; on
// learners/common/torch_learner.h: checkpoints, statistics, counters, the exploration and torch
// streams). What the paper-form switches choose is picked once, when the learner is built: the
// encoder (makeEncoder), the gate (makeGate), the recurrent state's handling (makeStateStore,
// recurrent_state.h), what Q sees of c, what the actor reads, how dQ/dc is computed (objectiveGradient)
// and what the actor maximizes, the actor's bound, how the targets follow, exploration's c and what
// epsilon counts, what a step-limit end stores, the critic's loss and whether its encoder learns; the
// per-step and per-update code tests no switch.
//
// Thread safety: one instance per thread; build instances from one thread (the networks initialize
// from torch's default generator, seeded for the construction; dropout then draws from the learner's
// own generator). With `threads: 2`
// an update runs its target pass on torch's inter-op pool while the calling thread runs the online
// pass. Constructing a learner changes no process-wide state; applyComputeSettings() does, when the
// job that runs the learner calls it.

#include <future>
#include <memory>
#include <span>

#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/params.h"
#include "dhea_params.h"
#include "flat_adam.h"
#include "flat_parameters.h"
#include "network.h"
#include "recurrent_state.h"
#include "replay_learner.h"

namespace auvlab::dhea {

/// A named configuration, registered as a learner alias with its own defaults. Every alias declares
/// the same parameter list (dhea_params.h), so `--set` changes any switch of any preset.
struct DheaPreset {
  const char* alias;
  const char* description;
  DheaParams defaults;
};
/// `base` with the decision, encoder and epsilon unit of an ablation.
constexpr DheaParams with(DheaParams base, DecisionKind decision, EncoderKind encoder,
                          EpsilonUnit epsilon_unit) {
  base.decision = decision;
  base.encoder = encoder;
  base.epsilon_unit = epsilon_unit;
  return base;
}
inline constexpr DheaParams kTuned{}, kPaper = DheaParams::paper();
/// The presets, declared once here (plugin.cpp declares and registers their aliases from this list), in
/// the order the registry lists them: `dhea_mecd`, the tuned default; `dhea_mecd_paper`, every element
/// as the paper writes it (docs/dhea-mecd.md); and the ablations, each one switch away from one of the
/// two: `dhea_single` (decision: single), `dhea_flat` (encoder: flat) and `dhea_paper_eps_step`
/// (dhea_mecd_paper with epsilon_unit: step). docs/dhea-mecd.md has the table of the paper
/// configuration's departures with their measured effect.
inline constexpr DheaPreset kPresets[] = {
    {"dhea_mecd", "DHEA-MECD, tuned (double-head encoder-attention, multi-expert decision)", kTuned},
    {"dhea_mecd_paper", "DHEA-MECD exactly as the paper writes it (recurrent GRUs, Eq. 26, 32, 25)", kPaper},
    {"dhea_single", "ablation: dhea_mecd with one expert and no gating (decision: single)",
     with(kTuned, DecisionKind::Single, kTuned.encoder, kTuned.epsilon_unit)},
    {"dhea_flat", "ablation: dhea_mecd with a flat MLP for the encoders and attention (encoder: flat)",
     with(kTuned, kTuned.decision, EncoderKind::Flat, kTuned.epsilon_unit)},
    {"dhea_paper_eps_step", "dhea_mecd_paper with epsilon decaying per environment step (epsilon_unit: step)",
     with(kPaper, kPaper.decision, kPaper.encoder, EpsilonUnit::Step)}};
inline std::span<const DheaPreset> presets() {
  return kPresets;
}
/// The parameter declarations of a preset's alias (defaults: the preset's); unknown alias: ConfigError.
std::vector<ParamDecl> declaredParams(const std::string& alias = "dhea_mecd");

class DheaMecdLearner final : public learning::ReplayLearner {
 public:
  DheaMecdLearner(const ObservationLayout& layout, const ParamSet& params, std::string alias = "dhea_mecd");
  /// One intra-op thread for torch and OpenBLAS, denormals flushed to zero (the settings the update
  /// was measured with, docs/dhea-mecd.md).
  void applyComputeSettings() const override;

  void beginEpisode(std::uint64_t seed) override;
  /// Decides (exploring when training), then advances the recurrent state.
  HybridAction act(std::span<const double> observation) override;
  /// Checks the maneuver and applies `truncation`, then stores the transition (the shared base).
  void observe(const Transition& t) override;
  /// The base's means (losses, mean Q per update; gate entropy and each expert's share of the steps
  /// per act) with epsilon and this episode's update count; counts a training episode.
  LearnerStats episodeStats() override;

  /// The greedy hybrid action for an observation from the current recurrent state, and the gate
  /// weights used (for tests). Does not advance the state; act() does.
  HybridAction greedy(const std::vector<double>& obs, torch::Tensor* alpha = nullptr);
  /// Q_final(z, d, c(z)) for every maneuver d from the current state (tests).
  std::vector<double> qValues(const std::vector<double>& obs);
  /// The TD target of Eq. 32 for one transition ending in `next_obs`, from zero recurrent state:
  /// reward + discount * max_d Q'(s', d, c'(s')) with the target networks (tests).
  double tdTarget(const std::vector<double>& next_obs, double reward, double discount);
  /// Zero recurrent state, as at an episode's start (beginEpisode calls it).
  void resetState();
  double epsilon() const;
  long trainingEpisodes() const { return episodes_; }
  /// How many maneuvers the learner chooses among (4, or 5 with hold).
  int maneuvers() const { return net_.discrete_actions; }
  /// Floats of recurrent state kept per transition (0 with zero-state GRUs).
  int stateDim() const;

 private:
  DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias,
                  const DheaParams& params);
  DheaMecdLearner(const ObservationLayout& layout, const ParamSet& given, std::string alias,
                  const DheaParams& params, NetworkConfig net);
  /// Module::load() replaced the parameters' storage: the flat buffers are pointed at again.
  void networksLoaded() override;
  /// What a transition keeps of the recurrent state (the store's; none with zero-state GRUs).
  std::vector<float> stateBefore() const override { return state_->before(); }
  std::vector<float> stateNow() const override { return state_->now(); }
  /// A minibatch from the replay, as tensors (`a` is c, [B, |c|]), with its stored recurrent state.
  struct Minibatch : learning::TensorBatch {
    BatchState state, next_state;
    ExpertState experts_state;
  };
  /// The critic step's results: z (with its graph when the encoder learns), the taken Q, the TD error
  /// and the loss of Eq. 33.
  struct CriticStep {
    torch::Tensor z, q, td, q_loss;
  };
  /// One gradient update from one minibatch (Algorithm 1's inner step).
  void gradientStep() override;
  Minibatch sampleMinibatch();
  /// Eq. 33-34 on the online encoder and experts, with the target from `target`.
  CriticStep criticStep(const Minibatch& m, std::future<torch::Tensor>& target);
  /// Eq. 35 on the actor through the fixed critic; returns the actor loss.
  double actorStep(const Minibatch& m, const torch::Tensor& z_fixed);
  /// Clipping, Adam and the soft target update of `blend` (null: none, `target_update: hard`) in one
  /// pass.
  void stepOptimizer(learning::FlatAdam& optimizer, learning::FlatParameters& online,
                     learning::FlatParameters* blend);
  /// The experts' h_{t-1} for the online pass: the minibatch's stored state, or none (zero-state).
  const ExpertState* expertsIn(const Minibatch& m) const { return state_->experts(m.experts_state); }
  /// How the targets follow after update number `update` (`target_update`, chosen once): the
  /// BatchNorm statistics (soft; its parameters follow in the optimizer's pass), every
  /// target_update_interval updates a hard copy, or both.
  void followSoft(long update);
  void followHard(long update);
  void followBoth(long update);
  /// One greedy decision and what advancing the recurrent state needs.
  struct Decision {
    HybridAction action;
    torch::Tensor z, alpha, h_actor;
    torch::Tensor q;  // Q_final(z, d, c) for every maneuver, [1, |D|]
  };
  Decision decide(std::span<const double> obs);
  void hardUpdateTargets();
  /// Lists the target modules' floating buffers with the online ones they follow (followed_buffers_).
  void listFollowedBuffers();
  /// Q_final(z, d, c) for every maneuver d: [batch, |D|] (masked per maneuver when `param_masking`).
  torch::Tensor allManeuvers(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                             torch::Tensor* alpha = nullptr, const ExpertState* state = nullptr) const;
  /// Q_final(z_j, d_j, c_j) for the given maneuvers only: [batch].
  torch::Tensor taken(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                      const torch::Tensor& d, torch::Tensor* alpha = nullptr,
                      const ExpertState* state = nullptr) const;
  /// The TD target y = r + gamma^n max_d Q'(s', d, c'(s')) from the target networks (Eq. 32); reads
  /// only the target networks, so it may run beside the online pass.
  torch::Tensor tdTarget(const torch::Tensor& s2, const torch::Tensor& r, const torch::Tensor& discount,
                         const BatchState& state);
  /// What the actor reads: the embedding z (Eq. 24), or the observation s (`actor_input`, chosen once).
  const torch::Tensor& actorInput(const torch::Tensor& z, const torch::Tensor& s) const {
    return actor_input_(z, s);
  }
  /// The mean over the batch that the actor maximizes (`actor_objective`, chosen once): Eq. 35 with the
  /// replayed d_j, or summed over every d (P-DQN).
  torch::Tensor replayedObjective(const torch::Tensor& z, const torch::Tensor& c, const torch::Tensor& d,
                                  const ExpertState* state);
  torch::Tensor everyManeuverObjective(const torch::Tensor& z, const torch::Tensor& c, const torch::Tensor& d,
                                       const ExpertState* state);

  DheaParams params_;
  NetworkConfig net_;
  Encoder encoder_, target_encoder_;  // makeEncoder: the DHEA encoder or the flat ablation
  Actor actor_{nullptr}, target_actor_{nullptr};
  Experts experts_{nullptr}, target_experts_{nullptr};
  // Encoder + experts (the critic) and actor parameters, online and target, each in one flat tensor.
  learning::FlatParameters critic_params_, actor_params_, target_critic_params_, target_actor_params_;
  std::unique_ptr<learning::FlatAdam> critic_opt_, actor_opt_;
  // The target encoder's and experts' floating buffers (BatchNorm statistics), each with the online
  // buffer it copies (listFollowedBuffers).
  std::vector<std::pair<torch::Tensor, torch::Tensor>> followed_buffers_;
  std::unique_ptr<RecurrentStateStore> state_;  // makeStateStore: zero-state or stored (R2D2)
  // What Q sees of c (`param_masking`): every maneuver's Q (maskedQ: maneuver d sees only c_d, MP-DQN;
  // or forward, over the whole c) and the replayed rows' c (masked to c_{d_j}, or whole).
  torch::Tensor (ExpertsImpl::*every_maneuver_q_)(const torch::Tensor& z, const torch::Tensor& c,
                                                  torch::Tensor* alpha_out,
                                                  const ExpertState* state) = &ExpertsImpl::maskedQ;
  torch::Tensor (*taken_parameters_)(const torch::Tensor& c, const torch::Tensor& d) = nullptr;
  const torch::Tensor& (*actor_input_)(const torch::Tensor& z, const torch::Tensor& s) = nullptr;
  // The actor's objective and its gradient dQ/dc at c (Eq. 35): forward mode, the kernels' reverse
  // mode, or autograd (objectiveGradient).
  using ObjectiveGradient = std::pair<torch::Tensor, torch::Tensor> (DheaMecdLearner::*)(
      const Minibatch& m, const torch::Tensor& z, const torch::Tensor& c);
  static ObjectiveGradient objectiveGradient(const DheaParams& p, bool stored_state);
  std::pair<torch::Tensor, torch::Tensor> forwardModeGradient(const Minibatch& m, const torch::Tensor& z,
                                                              const torch::Tensor& c);
  std::pair<torch::Tensor, torch::Tensor> reverseModeGradient(const Minibatch& m, const torch::Tensor& z,
                                                              const torch::Tensor& c);
  std::pair<torch::Tensor, torch::Tensor> autogradGradient(const Minibatch& m, const torch::Tensor& z,
                                                           const torch::Tensor& c);
  ObjectiveGradient objective_gradient_ = &DheaMecdLearner::autogradGradient;
  torch::Tensor (DheaMecdLearner::*actor_objective_)(const torch::Tensor& z, const torch::Tensor& c,
                                                     const torch::Tensor& d, const ExpertState* state) =
      &DheaMecdLearner::replayedObjective;
  // The gradient of the actor loss at c from dQ/dc (Eq. 35): -dQ/dc through tanh (Eq. 25), or
  // bounded by inverting gradients (`actor_output`).
  torch::Tensor (*actor_loss_gradient_)(const torch::Tensor& dq_dc, const torch::Tensor& c) = nullptr;
  // The targets the optimizer steps blend into (null: `target_update: hard`), and what follows an update.
  learning::FlatParameters *critic_blend_ = nullptr, *actor_blend_ = nullptr;
  void (DheaMecdLearner::*follow_targets_)(long update) = &DheaMecdLearner::followSoft;
  // An exploratory step (`exploration_params`): c uniform in [-1, 1]^4, or the actor's with action_noise.
  HybridAction (*explore_)(HybridAction greedy, Rng& rng, double epsilon, double noise,
                           int maneuvers) = nullptr;
  // What epsilon's n counts (`epsilon_unit`), and what a step-limit end stores (`truncation`: it
  // bootstraps from s', or is terminal).
  long DheaMecdLearner::*epsilon_count_ = &DheaMecdLearner::env_steps_;
  void (*at_step_limit_)(Transition& t) = nullptr;
  // The critic's loss of Eq. 33 with its backward (`balance_weight`: plus the load-balancing term, or
  // alone): {td, the loss} from the target y, the taken Q, the weights and the gate weights alpha; and
  // the online encoder's z for an update (with its graph, or frozen: without).
  std::pair<torch::Tensor, torch::Tensor> (*critic_loss_)(const torch::Tensor& y, const torch::Tensor& q,
                                                          const torch::Tensor& w, const torch::Tensor& alpha,
                                                          double weight) = nullptr;
  torch::Tensor (*encode_for_update_)(EncoderImpl& encoder, const torch::Tensor& s) = nullptr;
  long episodes_ = 0;  // training episodes (the paper's epsilon counts them)
  long episode_updates_ = 0;
  std::vector<std::string> expert_keys_;  // "expert_0" ...: each expert's share of the episode's steps
};

}  // namespace auvlab::dhea
