#include <cmath>

#include "auvlab/agents/agent.h"

namespace auvlab {

HybridAction GreedyAgent::act(const TrackingEnv& env) {
  HybridAction a;
  const int j = env.nearestTarget();
  if (j < 0) return a;  // hold
  const VehicleState& x = env.vehicle();
  const Vec3 r_B = x.R_WB().transpose() * (env.sensedTarget(j) - x.p_W);
  const double yaw_error = std::atan2(r_B.y(), r_B.x());
  const double pitch_error = std::atan2(r_B.z(), std::hypot(r_B.x(), r_B.y()));
  const AuvConfig& auv = env.scene().auv;
  const double dt = env.scene().episode.dt_s;
  // Rate that would remove the error within about two steps, as a fraction of the rate limit.
  const double yaw_cmd = yaw_error / (2.0 * dt) / (auv.max_yaw_rate_dps * kDegToRad);
  const double pitch_cmd = pitch_error / (2.0 * dt) / (auv.max_pitch_rate_dps * kDegToRad);
  constexpr double kAligned = 5.0 * kDegToRad;
  if (std::abs(yaw_error) > kAligned && std::abs(yaw_error) >= std::abs(pitch_error)) {
    a.d = static_cast<int>(Maneuver::Yaw);
    a.c[1] = std::clamp(yaw_cmd, -1.0, 1.0);
  } else if (std::abs(pitch_error) > kAligned) {
    a.d = static_cast<int>(Maneuver::Pitch);
    a.c[2] = std::clamp(pitch_cmd, -1.0, 1.0);
  } else {
    a.d = static_cast<int>(Maneuver::Accelerate);
    a.c[0] = 1.0;
  }
  return a;
}

void RandomAgent::beginEpisode(const TrackingEnv&, std::uint64_t seed) {
  rng_.reseed(Rng::derive(seed, "agent/random"));
}

HybridAction RandomAgent::act(const TrackingEnv&) {
  HybridAction a;
  a.d = static_cast<int>(rng_.below(kManeuvers));
  for (auto& c : a.c) c = rng_.uniform(-1.0, 1.0);
  return a;
}

std::vector<std::string> builtinAgentNames() {
  return {"greedy", "random"};
}

std::unique_ptr<Agent> makeBuiltinAgent(const std::string& name) {
  if (name == "greedy") return std::make_unique<GreedyAgent>();
  if (name == "random") return std::make_unique<RandomAgent>();
  return nullptr;
}

}  // namespace auvlab
