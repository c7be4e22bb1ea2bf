#pragma once
// The embodied execution layer (Sec. 4): turns a hybrid action (d, c) into actuator commands within the
// vehicle's limits.
//
//   d = accelerate: speed set-point += c[0] * max_accel * dt      (c[0] in [-1, 1])
//   d = yaw:        yaw rate command  = c[1] * max_yaw_rate       for this step
//   d = pitch:      pitch rate command = c[2] * max_pitch_rate    for this step
//   d = brake:      speed set-point -= (c[3] + 1) / 2 * max_brake * dt
//   d = hold:       keep the set-point, no turn
// Only the selected maneuver's parameter is used (the others are ignored), as in parameterized-action
// MDPs. A surge autopilot tracks the set-point: thrust = drag(u_sp) + gain (m + m_a,x) (u_sp - u_r),
// clipped to [-max_reverse_thrust, max_thrust]; the set-point stays in [0, max_speed].

#include <string>

#include "auvlab/execution/hybrid_action.h"
#include "auvlab/scene/scene_types.h"
#include "auvlab/world/vehicle.h"

namespace auvlab {

class ExecutionLayer {
 public:
  explicit ExecutionLayer(const AuvConfig& config) : c_(config) {}
  void reset(double speed_setpoint = 0.0) { u_sp_ = speed_setpoint; }
  /// The actuator command for this step; `u_r` is the current surge speed through the water.
  ActuatorCommand apply(const HybridAction& action, double u_r, const VehicleDynamics& vehicle, double dt);
  double speedSetpoint() const { return u_sp_; }

 private:
  AuvConfig c_;
  double u_sp_ = 0.0;
};

}  // namespace auvlab
