#pragma once
// Epsilon-greedy exploration of a hybrid action, shared by DHEA-MECD and P-DQN: with probability
// epsilon a random maneuver with uniform parameters (with the actor's c plus small noise a random
// "yaw" would barely turn, and early episodes would never see the target; the paper only says
// epsilon-greedy, so this is a parameter), otherwise the greedy action; c gets Gaussian noise of std
// `noise`, clipped to [-1, 1], whenever it is the actor's.

#include <algorithm>

#include "auvlab/common/rng.h"
#include "auvlab/execution/hybrid_action.h"

namespace auvlab::learning {

/// `maneuvers`: how many maneuvers the learner chooses among (the first ones of Maneuver);
/// `uniform_params` false: an exploratory step keeps the greedy c and adds the noise to it.
inline HybridAction explore(HybridAction greedy, Rng& rng, double epsilon, double noise,
                            int maneuvers = kManeuvers, bool uniform_params = true) {
  if (rng.uniform() < epsilon) {
    greedy.d = static_cast<int>(rng.below(static_cast<std::uint64_t>(maneuvers)));
    if (uniform_params) {
      for (auto& c : greedy.c) c = rng.uniform(-1.0, 1.0);
      return greedy;
    }
  }
  for (auto& c : greedy.c) c = std::clamp(c + noise * rng.normal(), -1.0, 1.0);
  return greedy;
}

}  // namespace auvlab::learning
