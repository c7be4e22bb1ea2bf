#pragma once
// What a classical agent acts on (agents/agent.h): the observation and the privileged state that
// built-in controllers, planner trackers and the supervisor read this step, as an interface that
// TrackingEnv implements. Learners do not see it: they act on the observation alone
// (plugin_api/learner.h).
//
// Thread safety: read-only; valid while the environment it views is not stepped.

#include <vector>

#include "auvlab/common/math.h"
#include "auvlab/scene/scene_types.h"
#include "auvlab/world/collision_world.h"
#include "auvlab/world/vehicle.h"

namespace auvlab {

class AgentView {
 public:
  virtual ~AgentView() = default;
  /// The normalized observation of this step (env/observation.h).
  virtual const std::vector<double>& observation() const = 0;
  virtual const SceneConfig& scene() const = 0;
  /// The vehicle's true state.
  virtual const VehicleState& vehicle() const = 0;
  /// The execution layer's speed set-point (m/s).
  virtual double speedSetpoint() const = 0;
  /// The ocean current's velocity at p_W now (world frame, m/s).
  virtual Vec3 currentVelocity(const Vec3& p_W) const = 0;
  /// The episode's collision world (obstacles placed for this step).
  virtual const CollisionWorld& collision() const = 0;
  /// The nearest obstacles and the seabed as sensed this step.
  virtual const Surroundings& surroundings() const = 0;
  virtual double time() const = 0;
  /// Index of the nearest uncaptured target (true positions), -1 when all are captured.
  virtual int nearestTarget() const = 0;
  /// The sensed position of target i: its true position moved along the line of sight by this step's
  /// range error.
  virtual Vec3 sensedTarget(int i) const = 0;
  /// A world point as the vehicle's sonar senses it this step: the range from the AUV to p_W plus the
  /// range error (floored at zero), along the same line of sight.
  virtual Vec3 sensedPoint(const Vec3& p_W) const = 0;
};

}  // namespace auvlab
