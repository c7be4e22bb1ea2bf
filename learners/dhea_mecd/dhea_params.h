#pragma once
// DHEA-MECD's parameters as one typed struct, listed once in describe() (auvlab/plugin_api/typed_params.h):
// the same list declares them to the registry (names, ranges, the defaults of either configuration)
// and reads them, once, when a learner is built. Choices are enums.
//
// Thread safety: a value type.

#include "auvlab/plugin_api/typed_params.h"
#include "update_schedule.h"

namespace auvlab::dhea {

enum class TargetUpdate { Soft, Hard, Both };
enum class EpsilonUnit { Step, Episode };
enum class ExplorationParams { Uniform, Actor };
enum class RecurrentState { Zero, Stored };
enum class GateScore { Normalized, Paper };
enum class Truncation { Bootstrap, Terminal };
enum class EncoderKind { Dhea, Flat };
enum class DecisionKind { Mecd, Single };
enum class BiasInit { Zero, Uniform };
enum class EncoderInput { Centered, Unit };
enum class ActorOutput { Tanh, InvertingGradients };
enum class ActorObjective { ReplayAction, AllActions };
enum class ActorInput { Embedding, Observation };
enum class SpaceGroup { Bearing, Preset };

/// The defaults are the tuned configuration's (`dhea_mecd`); paper() gives `dhea_mecd_paper`'s.
struct DheaParams {
  long experts = 5;
  long top_k = 2;
  double lr_experts = 3e-4;  // Table 1: 1e-3 (docs/dhea-mecd.md, the critic's rate)
  double lr_actor = 1e-4;    // Table 1: 1e-3 (docs/dhea-mecd.md, the schedule)
  double encoder_lr_scale = 0.01;
  double gamma = 0.95;
  long target_update_interval = 200;
  double tau = 0.005;
  TargetUpdate target_update = TargetUpdate::Soft;
  long batch_size = 64;
  long buffer_size = 200000;
  double grad_clip = 1.0;
  double epsilon_start = 1.0;
  double epsilon_decay = 0.0002;
  EpsilonUnit epsilon_unit = EpsilonUnit::Step;
  double epsilon_min = 0.05;
  ExplorationParams exploration_params = ExplorationParams::Uniform;
  double action_noise = 0.2;
  bool hold_maneuver = true;
  RecurrentState recurrent_state = RecurrentState::Zero;
  GateScore gate_score = GateScore::Normalized;
  long n_step = 3;
  Truncation truncation = Truncation::Bootstrap;
  double per_alpha = 0.0;  // uniform replay; the paper prioritizes (Eq. 31)
  double per_beta = 0.4;
  long per_beta_steps = 100000;
  double balance_weight = 0.0;
  EncoderKind encoder = EncoderKind::Dhea;
  DecisionKind decision = DecisionKind::Mecd;
  BiasInit bias_init = BiasInit::Zero;
  EncoderInput encoder_input = EncoderInput::Centered;
  bool param_masking = true;
  ActorOutput actor_output = ActorOutput::InvertingGradients;
  ActorObjective actor_objective = ActorObjective::ReplayAction;
  ActorInput actor_input = ActorInput::Embedding;
  SpaceGroup space_group = SpaceGroup::Bearing;  // encoder_grouping.h
  long encoder_width = 64;
  long token_dim = 48;
  long z_dim = 64;
  long expert_hidden = 64;
  double dropout = 0.0;  // the paper has dropout in Eq. 21-22 (the paper configuration: 0.1)
  long threads = 1;
  long seed = 1;
  learning::UpdateSchedule schedule{1000};  // warm-up; Algorithm 1: one update per environment step

  /// Every element as the paper writes it (docs/dhea-mecd.md lists the departures of the tuned one).
  static constexpr DheaParams paper();
};

template <class V>
void describe(V& v, DheaParams& p) {
  v.field("experts", p.experts, {.min = 1, .max = 64, .doc = "N, number of experts (Table 1)"});
  v.field("top_k", p.top_k, {.min = 1, .max = 64, .doc = "k, experts selected per step (Table 1)"});
  v.field("lr_experts", p.lr_experts,
          {.min = 1e-7, .max = 1.0, .doc = "alpha, expert (and encoder) learning rate (Table 1)"});
  v.field("lr_actor", p.lr_actor,
          {.min = 1e-7, .max = 1.0, .doc = "beta, continuous network learning rate (Table 1)"});
  v.field(
      "encoder_lr_scale", p.encoder_lr_scale,
      {.min = 0.0,
       .max = 1.0,
       .doc = "the encoder's learning rate as a fraction of lr_experts (the paper trains it with the experts "
              "at alpha: 1; 0 keeps it as initialized)"});
  v.field("gamma", p.gamma, {.min = 0.0, .max = 0.9999, .doc = "discount factor (Table 1)"});
  v.field("target_update_interval", p.target_update_interval,
          {.min = 1,
           .max = 1000000,
           .doc = "T_update, updates between hard target copies (target_update hard or both)"});
  v.field("tau", p.tau,
          {.min = 0.0, .max = 1.0, .doc = "soft target update rate (Algorithm 1; the paper gives no value)"});
  enumField(v, "target_update", p.target_update,
            {{"soft", TargetUpdate::Soft}, {"hard", TargetUpdate::Hard}, {"both", TargetUpdate::Both}},
            {.doc = "how targets follow the online networks (Algorithm 1: soft, every update)"});
  v.field("batch_size", p.batch_size, {.min = 1, .max = 4096, .doc = "B_batch (Table 1)"});
  v.field("buffer_size", p.buffer_size, {.min = 100, .max = 10000000, .doc = "M, replay capacity (Table 1)"});
  v.field("grad_clip", p.grad_clip, {.min = 0.0, .max = 1000.0, .doc = "gradient-norm clipping (Table 1)"});
  v.field("epsilon_start", p.epsilon_start, {.min = 0.0, .max = 1.0, .doc = "epsilon_0 (Table 1)"});
  v.field("epsilon_decay", p.epsilon_decay,
          {.min = 0.0,
           .max = 1.0,
           .doc = "lambda_epsilon (Table 1): epsilon = eps_min + (eps_0 - eps_min) exp(-lambda n)"});
  enumField(v, "epsilon_unit", p.epsilon_unit,
            {{"step", EpsilonUnit::Step}, {"episode", EpsilonUnit::Episode}},
            {.doc = "what n counts in the epsilon decay: environment steps or training episodes"});
  v.field("epsilon_min", p.epsilon_min,
          {.min = 0.0, .max = 1.0, .doc = "floor of epsilon (the paper gives none)"});
  enumField(v, "exploration_params", p.exploration_params,
            {{"uniform", ExplorationParams::Uniform}, {"actor", ExplorationParams::Actor}},
            {.doc = "an exploratory step's c: uniform in [-1, 1]^4, or the actor's c with action_noise"});
  v.field("action_noise", p.action_noise,
          {.min = 0.0, .max = 2.0, .doc = "std of the Gaussian exploration noise on c (greedy steps)"});
  v.field(
      "hold_maneuver", p.hold_maneuver,
      {.doc =
           "a fifth maneuver, hold (keep the set-point); Sec. 3.3 has four: accelerate, yaw, turn, brake"});
  enumField(
      v, "recurrent_state", p.recurrent_state,
      {{"zero", RecurrentState::Zero}, {"stored", RecurrentState::Stored}},
      {.doc = "GRUs start each step from zero, or are recurrent (Eq. 24, 28) with the state stored in replay "
              "(R2D2)"});
  enumField(v, "gate_score", p.gate_score,
            {{"normalized", GateScore::Normalized}, {"paper", GateScore::Paper}},
            {.doc = "Eq. 26 on layer-normalized z / sqrt(key_dim), or as written"});
  v.field("n_step", p.n_step,
          {.min = 1,
           .max = 100,
           .doc = "n of the n-step TD target (1: Eq. 32's one-step target; learners/common/n_step.h)"});
  enumField(v, "truncation", p.truncation,
            {{"bootstrap", Truncation::Bootstrap}, {"terminal", Truncation::Terminal}},
            {.doc = "a step-limit end bootstraps from s', or is treated as terminal"});
  v.field("per_alpha", p.per_alpha, {.min = 0.0, .max = 1.0, .doc = "prioritization exponent"});
  v.field("per_beta", p.per_beta,
          {.min = 0.0, .max = 1.0, .doc = "initial importance-sampling exponent, annealed to 1"});
  v.field("per_beta_steps", p.per_beta_steps,
          {.min = 1, .max = 100000000, .doc = "updates over which beta reaches 1"});
  v.field(
      "balance_weight", p.balance_weight,
      {.min = 0.0,
       .max = 10.0,
       .doc = "weight of the load-balancing loss (squared coefficient of variation of expert importance)"});
  enumField(v, "encoder", p.encoder, {{"dhea", EncoderKind::Dhea}, {"flat", EncoderKind::Flat}},
            {.doc = "ablation: dhea (Sec. 5.1) or a flat MLP"});
  enumField(v, "decision", p.decision, {{"mecd", DecisionKind::Mecd}, {"single", DecisionKind::Single}},
            {.doc = "ablation: mecd (Sec. 5.2) or one expert"});
  enumField(
      v, "bias_init", p.bias_init, {{"zero", BiasInit::Zero}, {"uniform", BiasInit::Uniform}},
      {.doc = "the DHEA encoder's linear biases at the start: zero, or LibTorch's U(+-1/sqrt(fan_in)) (the "
              "paper gives no initialization)"});
  enumField(v, "encoder_input", p.encoder_input,
            {{"centered", EncoderInput::Centered}, {"unit", EncoderInput::Unit}},
            {.doc = "the DHEA encoder reads 2 s - 1 (centered), or s in [0, 1] as Sec. 4 gives it"});
  v.field("param_masking", p.param_masking,
          {.doc = "Q(z, d, c) sees only maneuver d's parameter (MP-DQN's multi-pass; off: all of c)"});
  enumField(v, "actor_output", p.actor_output,
            {{"tanh", ActorOutput::Tanh}, {"inverting_gradients", ActorOutput::InvertingGradients}},
            {.doc = "bound c by tanh (Eq. 25) or by inverting gradients (Hausknecht and Stone 2016)"});
  enumField(v, "actor_objective", p.actor_objective,
            {{"replay_action", ActorObjective::ReplayAction}, {"all_actions", ActorObjective::AllActions}},
            {.doc = "Eq. 35 with the replayed d_j, or summed over every d (P-DQN)"});
  enumField(
      v, "actor_input", p.actor_input,
      {{"embedding", ActorInput::Embedding}, {"observation", ActorInput::Observation}},
      {.doc = "the continuous action network reads the policy embedding z (Eq. 24) or the observation s, as "
              "MP-DQN's parameter network does"});
  enumField(
      v, "space_group", p.space_group, {{"bearing", SpaceGroup::Bearing}, {"preset", SpaceGroup::Preset}},
      {.doc = "what the space encoder reads: the nearest target's bearing, the preset's other space features "
              "going to the barrier encoder (bearing), or the observation preset's space group (preset, all "
              "Sec. 5.1 names)"});
  v.field("encoder_width", p.encoder_width, {.min = 8, .max = 4096, .doc = "d, encoder width"});
  v.field("token_dim", p.token_dim,
          {.min = 6, .max = 4096, .doc = "n, token width (divisible by the 6 heads)"});
  v.field("z_dim", p.z_dim, {.min = 4, .max = 4096, .doc = "policy embedding width"});
  v.field("expert_hidden", p.expert_hidden, {.min = 4, .max = 4096, .doc = "expert GRU-MLP width"});
  v.field("dropout", p.dropout,
          {.min = 0.0, .max = 0.9, .doc = "dropout in the feed-forward and projection blocks"});
  v.field(
      "threads", p.threads,
      {.min = 1,
       .max = 2,
       .doc =
           "CPU threads of an update: 1 in sequence, 2 with the target pass beside the online pass (torch's "
           "intra-op threads stay 1)"});
  v.field("seed", p.seed, {.min = 0, .max = 2000000000, .doc = "network initialization and sampling seed"});
  describe(v, p.schedule);
}

/// Where `auvlab tune` searches DHEA-MECD (docs/tuning.md), both configurations alike (each range holds
/// both defaults): the experts' and the actor's step sizes, the encoder's rate, the discount, the
/// exploration schedule and what the space encoder reads.
inline std::vector<std::pair<std::string, ParamSearch>> searchSpace() {
  return {{"lr_experts", ParamSearch::range(3e-5, 3e-3, true)},
          {"lr_actor", ParamSearch::range(1e-5, 3e-3, true)},
          {"encoder_lr_scale", ParamSearch::range(1e-3, 1.0, true)},
          {"gamma", ParamSearch::range(0.9, 0.995)},
          {"epsilon_decay", ParamSearch::range(5e-5, 1e-3, true)},
          {"space_group", ParamSearch::among()}};
}

constexpr DheaParams DheaParams::paper() {
  DheaParams p;
  p.lr_experts = 1e-3;
  p.lr_actor = 1e-3;
  p.per_alpha = 0.6;
  p.dropout = 0.1;
  p.encoder_lr_scale = 1.0;
  p.epsilon_unit = EpsilonUnit::Episode;
  p.epsilon_min = 0.0;
  p.hold_maneuver = false;
  p.recurrent_state = RecurrentState::Stored;
  p.gate_score = GateScore::Paper;
  p.n_step = 1;
  p.encoder_input = EncoderInput::Unit;
  p.param_masking = false;
  p.actor_output = ActorOutput::Tanh;
  p.space_group = SpaceGroup::Preset;
  return p;
}

}  // namespace auvlab::dhea
