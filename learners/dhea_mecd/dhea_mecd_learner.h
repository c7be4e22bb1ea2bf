#pragma once
// The DHEA-MECD learner (paper Sec. 5-6, Algorithm 1), registered as the learner plugin `dhea_mecd`.
// Defaults are the paper's Table 1: 5 experts, k = 2, learning rates 1e-3, gamma 0.95, T_update 200,
// batch 64, buffer 200,000, gradient clip 1.0, epsilon_0 = 1.0 with decay 0.0002.
//
// Choices where the paper is silent (all parameters; docs/dhea-mecd.md): epsilon decays per
// environment step as eps_min + (eps_0 - eps_min) exp(-decay t); target networks are updated softly
// (tau) every update and copied hard every T_update updates (`target_update: soft|hard|both`); the
// encoder is trained by the critic loss only (the actor sees z detached, as the "fixed critic" of
// Eq. 35 suggests); an exploratory (epsilon) step is a uniform hybrid action, and greedy steps add
// Gaussian noise of `action_noise` to c.
//
// Departures from the paper, each a parameter, measured in docs/dhea-mecd.md (the algorithm as written
// did not learn here): Q sees only the chosen maneuver's parameter (`param_masking`, MP-DQN), the actor
// output is bounded by inverting gradients instead of tanh (`actor_output`), and the TD target is
// n-step (`n_step` 3). Parameters live in flat buffers (learners/common/flat_parameters.h) so that
// Adam, clipping and the soft target update are one pass over them (learners/common/flat_adam.h).
//
// Thread safety: one instance per thread. With `threads: 2` an update runs its target pass on torch's
// inter-op pool while the calling thread runs the online pass; torch's intra-op thread count is set
// to 1 (process-wide) by the constructor.

#include <memory>

#include "auvlab/learning/learner.h"
#include "auvlab/plugin/params.h"
#include "flat_adam.h"
#include "flat_parameters.h"
#include "n_step.h"
#include "network.h"
#include "replay_buffer.h"

namespace auvlab::dhea {

std::vector<ParamDecl> declaredParams();

class DheaMecdLearner final : public Learner {
 public:
  DheaMecdLearner(const ObservationLayout& layout, const ParamSet& params);
  std::string name() const override { return "dhea_mecd"; }

  void beginEpisode(const TrackingEnv& env, std::uint64_t seed) override;
  HybridAction act(const TrackingEnv& env) override;
  void setTraining(bool training) override { training_ = training; }
  void observe(const Transition& t) override;
  int update() override;
  LearnerStats episodeStats() override;
  void save(const std::string& directory) const override;
  void load(const std::string& directory) override;

  /// The greedy hybrid action for an observation, and the gate weights used (for tests).
  HybridAction greedy(const std::vector<double>& obs, torch::Tensor* alpha = nullptr);
  double epsilon() const;
  long environmentSteps() const { return env_steps_; }
  long updates() const { return updates_; }

 private:
  /// The networks and target networks under their checkpoint names (one list for save and load).
  std::vector<std::pair<std::string, torch::nn::Module*>> namedModules() const;
  void hardUpdateTargets();
  /// Q_final(z, d, c) for every maneuver d: [batch, |D|] (masked per maneuver when `param_masking`).
  torch::Tensor allManeuvers(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                             torch::Tensor* alpha = nullptr) const;
  /// Q_final(z_j, d_j, c_j) for the given maneuvers only: [batch].
  torch::Tensor taken(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                      const torch::Tensor& d, torch::Tensor* alpha = nullptr) const;
  /// The TD target y = r + gamma^n max_d Q'(s', d, c'(s')) from the target networks (Eq. 32); reads
  /// only the target networks, so it may run beside the online pass.
  torch::Tensor tdTarget(const torch::Tensor& s2, const torch::Tensor& r, const torch::Tensor& discount);
  /// The mean over the batch that the actor maximizes (Eq. 35, or its all-maneuver variant).
  torch::Tensor actorObjective(const torch::Tensor& z, const torch::Tensor& c, const torch::Tensor& d);

  NetworkConfig net_;
  ParamSet params_;
  Encoder encoder_{nullptr}, target_encoder_{nullptr};
  Actor actor_{nullptr}, target_actor_{nullptr};
  Experts experts_{nullptr}, target_experts_{nullptr};
  // Encoder + experts (the critic) and actor parameters, online and target, each in one flat tensor.
  learning::FlatParameters critic_params_, actor_params_, target_critic_params_, target_actor_params_;
  std::unique_ptr<learning::FlatAdam> critic_opt_, actor_opt_;
  std::unique_ptr<learning::PrioritizedReplay> replay_;
  std::unique_ptr<learning::NStepAccumulator> n_step_;
  Rng rng_;
  bool training_ = true;
  long env_steps_ = 0, updates_ = 0;
  // Episode statistics.
  double sum_q_loss_ = 0, sum_actor_loss_ = 0, sum_q_ = 0, sum_entropy_ = 0;
  long episode_updates_ = 0, episode_acts_ = 0;
  std::vector<long> expert_counts_;
};

}  // namespace auvlab::dhea
