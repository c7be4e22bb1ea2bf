#pragma once
// How the baselines turn their native action into the hybrid action (d, c) of the environment.
//
// - Continuous relaxation (DDPG, SAC; Hausknecht and Stone 2016): a 9-vector in [-1, 1]^9, the first
//   |D| = 5 entries score the maneuvers (d = argmax), the last 4 are c.
// - A discrete table (DQN): every maneuver with a few fixed parameter values.

#include <torch/torch.h>

#include <array>
#include <vector>

#include "auvlab/execution/hybrid_action.h"

namespace auvlab::learning {

inline constexpr int kContinuousDim = kManeuvers + kActionParams;

inline HybridAction fromContinuous(const torch::Tensor& a) {  // a: [9] or [1, 9]
  const torch::Tensor v = a.reshape({kContinuousDim}).to(torch::kFloat32).contiguous();
  const float* p = v.data_ptr<float>();
  HybridAction h;
  h.d = 0;
  for (int i = 1; i < kManeuvers; ++i)
    if (p[i] > p[h.d]) h.d = i;
  for (int k = 0; k < kActionParams; ++k)
    h.c[static_cast<std::size_t>(k)] = std::clamp(static_cast<double>(p[kManeuvers + k]), -1.0, 1.0);
  return h;
}

/// DQN's action set: accelerate {+1, +0.5}, yaw and pitch {-1, -0.4, +0.4, +1}, brake {half, full},
/// hold: 13 actions.
inline const std::vector<HybridAction>& discreteTable() {
  static const std::vector<HybridAction> table = [] {
    std::vector<HybridAction> t;
    auto add = [&](Maneuver m, int k, double c) {
      HybridAction a;
      a.d = static_cast<int>(m);
      if (k >= 0) a.c[static_cast<std::size_t>(k)] = c;
      t.push_back(a);
    };
    for (double c : {1.0, 0.5}) add(Maneuver::Accelerate, 0, c);
    for (double c : {-1.0, -0.4, 0.4, 1.0}) add(Maneuver::Yaw, 1, c);
    for (double c : {-1.0, -0.4, 0.4, 1.0}) add(Maneuver::Pitch, 2, c);
    for (double c : {0.0, 1.0}) add(Maneuver::Brake, 3, c);
    add(Maneuver::Hold, -1, 0.0);
    return t;
  }();
  return table;
}

}  // namespace auvlab::learning
