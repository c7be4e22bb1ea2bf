#pragma once
// Epsilon-greedy exploration of a hybrid action, shared by DHEA-MECD and P-DQN: with probability
// epsilon a uniform hybrid action (a random maneuver and uniform parameters: with the actor's c plus
// small noise a random "yaw" would barely turn, and early episodes would never see the target; the
// paper only says epsilon-greedy on d, this is our reading for the parameters), otherwise the greedy
// action with Gaussian noise of std `noise` on c, clipped to [-1, 1].

#include <algorithm>

#include "auvlab/common/rng.h"
#include "auvlab/env/execution.h"

namespace auvlab::learning {

inline HybridAction explore(HybridAction greedy, Rng& rng, double epsilon, double noise) {
  if (rng.uniform() < epsilon) {
    greedy.d = static_cast<int>(rng.below(kManeuvers));
    for (auto& c : greedy.c) c = rng.uniform(-1.0, 1.0);
  } else {
    for (auto& c : greedy.c) c = std::clamp(c + noise * rng.normal(), -1.0, 1.0);
  }
  return greedy;
}

}  // namespace auvlab::learning
