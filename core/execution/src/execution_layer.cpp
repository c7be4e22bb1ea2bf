#include "auvlab/execution/execution_layer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace auvlab {

const char* maneuverName(int d) {
  static const char* names[] = {"accelerate", "yaw", "pitch", "brake", "hold"};
  return (d >= 0 && d < kManeuvers) ? names[d] : "invalid";
}

ActuatorCommand ExecutionLayer::apply(const HybridAction& action, double u_r, const VehicleDynamics& vehicle,
                                      double dt) {
  if (action.d < 0 || action.d >= kManeuvers)
    throw std::invalid_argument("discrete action out of range: " + std::to_string(action.d));
  std::array<double, kActionParams> c;
  for (int i = 0; i < kActionParams; ++i)
    c[i] = std::isfinite(action.c[i]) ? std::clamp(action.c[i], -1.0, 1.0) : 0.0;

  ActuatorCommand cmd;
  switch (static_cast<Maneuver>(action.d)) {
    case Maneuver::Accelerate:
      u_sp_ += c[0] * c_.max_accel_mps2 * dt;
      break;
    case Maneuver::Yaw:
      cmd.yaw_rate_rps = c[1] * c_.max_yaw_rate_dps * kDegToRad;
      break;
    case Maneuver::Pitch:
      cmd.pitch_rate_rps = c[2] * c_.max_pitch_rate_dps * kDegToRad;
      break;
    case Maneuver::Brake:
      u_sp_ -= 0.5 * (c[3] + 1.0) * c_.max_brake_mps2 * dt;
      break;
    case Maneuver::Hold:
      break;
  }
  u_sp_ = std::clamp(u_sp_, 0.0, c_.max_speed_mps);
  const double m_eff = c_.mass_kg + c_.added_mass_kg.x();
  const double thrust = vehicle.surgeDrag(u_sp_) + c_.speed_gain_per_s * m_eff * (u_sp_ - u_r);
  cmd.thrust_n = std::clamp(thrust, -c_.max_reverse_thrust_n, c_.max_thrust_n);
  return cmd;
}

}  // namespace auvlab
