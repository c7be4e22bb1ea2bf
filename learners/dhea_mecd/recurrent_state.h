#pragma once
// How DHEA-MECD's learner keeps its GRUs' recurrent state (`recurrent_state`), a strategy chosen once
// when the learner is built (makeStateStore): zero-state GRUs (the tuned default: every step starts
// from h = 0 and nothing is kept) or Eq. 24 and 28 as written, the state advanced with each executed
// action and kept with each transition in replay at s and at s' (R2D2's stored state, Kapturowski et
// al. 2019). The learner's per-step and per-update code asks the store and tests no switch.
//
// Thread safety: one store per learner, used by one thread at a time.

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "auvlab/plugin_api/learner.h"
#include "network.h"

namespace auvlab::dhea {

/// A batch's stored state: the actor's [B, H_a] and the experts' [N, B, H] (undefined: zero-state).
struct BatchState {
  torch::Tensor actor, experts;
};

class RecurrentStateStore {
 public:
  virtual ~RecurrentStateStore() = default;
  /// Floats kept per transition at s and at s' (0: nothing is kept).
  virtual int dim() const = 0;
  /// Zero state, as at an episode's start.
  virtual void reset() = 0;
  /// The actor's h_{t-1} for acting, [1, H_a] (undefined: zero-state).
  virtual const torch::Tensor& actor() const = 0;
  /// The experts' h_{t-1} for acting (null: zero-state).
  virtual const ExpertState* experts() const = 0;
  /// A replayed batch's experts' state as the passes take it: `stored` itself, or null (zero-state).
  virtual const ExpertState* experts(const ExpertState& stored) const = 0;
  /// h_t from the decision's embedding z [1, z], the actor's new state h_actor [1, H_a] and the executed
  /// action (the experts' GRUs read [z; c]); h_{t-1} is kept for before().
  virtual void advance(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& h_actor,
                       const HybridAction& executed) = 0;
  /// The flat state before the last action (h_{t-1}) and now (h_t): dim() floats each.
  virtual std::vector<float> before() const = 0;
  virtual std::vector<float> now() const = 0;
  /// A replayed batch's flat state [B * dim()] as tensors.
  virtual BatchState batch(const std::vector<float>& flat, int64_t B) const = 0;
  /// Zero state for B rows.
  virtual BatchState zeros(int64_t B) const = 0;
};

/// Floats of state per transition the configuration keeps (0 with zero-state GRUs).
int storedStateDim(const NetworkConfig& c);
/// The store NetworkConfig::stored_state names; `param_masking`: the experts' h_t of an executed
/// action comes from that maneuver's pass (MP-DQN's masking), else from the pass over the whole c.
std::unique_ptr<RecurrentStateStore> makeStateStore(const NetworkConfig& c, bool param_masking);

}  // namespace auvlab::dhea
