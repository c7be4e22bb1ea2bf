#pragma once
// The hybrid action of the tracking MDP (Sec. 3.3): a discrete maneuver d and a continuous parameter per
// maneuver, each in [-1, 1]; what every policy (agent or learner) returns and the execution layer
// (execution/execution_layer.h) turns into actuator commands. Only the selected maneuver's parameter is
// used, as in parameterized-action MDPs.
//
// Thread safety: plain values.

#include <array>

namespace auvlab {

enum class Maneuver : int { Accelerate = 0, Yaw = 1, Pitch = 2, Brake = 3, Hold = 4 };
inline constexpr int kManeuvers = 5;
inline constexpr int kActionParams = 4;
const char* maneuverName(int d);

struct HybridAction {
  int d = static_cast<int>(Maneuver::Hold);
  std::array<double, kActionParams> c{0, 0, 0, 0};
};

}  // namespace auvlab
