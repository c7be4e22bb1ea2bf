#include <cmath>
#include <limits>

#include "auvlab/agents/agent.h"

namespace auvlab {

HybridAction steerToward(const AgentView& env, const Vec3& p_goal_W, double speed_fraction) {
  return steerFrom(env.vehicle(), env.speedSetpoint(), env.scene().auv, env.scene().episode.dt_s, p_goal_W,
                   speed_fraction);
}

HybridAction steerFrom(const VehicleState& x, double speed_setpoint, const AuvConfig& auv, double dt,
                       const Vec3& p_goal_W, double speed_fraction) {
  HybridAction a;
  const Vec3 r_B = x.R_WB().transpose() * (p_goal_W - x.p_W);
  const double yaw_error = std::atan2(r_B.y(), r_B.x());
  const double pitch_error = std::atan2(r_B.z(), std::hypot(r_B.x(), r_B.y()));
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
    const double u_target = std::clamp(speed_fraction, 0.0, 1.0) * auv.max_speed_mps;
    const double change = (u_target - speed_setpoint) / (auv.max_accel_mps2 * dt);
    a.d = static_cast<int>(Maneuver::Accelerate);
    a.c[0] = std::clamp(change, -1.0, 1.0);
  }
  return a;
}

Vec3 nearestHazard(const AgentView& env, double* distance) {
  const Vec3 p_W = env.vehicle().p_W;
  const WorkspaceConfig& ws = env.scene().workspace;
  // The nearest wall: the smallest of the six distances to the faces of the box.
  Vec3 p_W_hazard = p_W;
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
    for (const double bound : {ws.min[axis], ws.max[axis]})
      if (std::abs(p_W[axis] - bound) < best) {
        best = std::abs(p_W[axis] - bound);
        p_W_hazard = p_W;
        p_W_hazard[axis] = bound;
      }
  const Surroundings& around = env.surroundings();
  if (around.seabed.found() && around.seabed.distance < best) {
    best = around.seabed.distance;
    p_W_hazard = around.seabed.p_W_object;
  }
  for (const auto& o : around.obstacles)
    if (o.distance < best) {
      best = o.distance;
      p_W_hazard = o.p_W_object;
    }
  if (distance) *distance = best;
  return p_W_hazard;
}

HybridAction AdversaryAgent::act(const AgentView& env) {
  const Vec3 p_W = env.vehicle().p_W, p_W_hazard = nearestHazard(env);
  // Aim beyond the point, so that the vehicle is still at full speed when it gets there.
  const Vec3 toward = p_W_hazard - p_W;
  return steerToward(env,
                     p_W_hazard + (toward.norm() > 1e-6 ? Vec3(10.0 * toward.normalized()) : Vec3::Zero()));
}

HybridAction GreedyAgent::act(const AgentView& env) {
  const int j = env.nearestTarget();
  if (j < 0) return HybridAction{};  // hold
  return steerToward(env, env.sensedTarget(j));
}

void RandomAgent::beginEpisode(const AgentView&, std::uint64_t seed) {
  rng_.reseed(Rng::derive(seed, "agent/random"));
}

HybridAction RandomAgent::act(const AgentView&) {
  HybridAction a;
  a.d = static_cast<int>(rng_.below(kManeuvers));
  for (auto& c : a.c) c = rng_.uniform(-1.0, 1.0);
  return a;
}

}  // namespace auvlab
