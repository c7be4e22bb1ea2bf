#pragma once
// The AUV's rigid-body dynamics, run by Bullet (double precision). Translational motion follows
// Eq. 3-4: M dv_a/dt = f_u + f_h(v_r) + f_d with v_r = v_a - v_c(p_a, t). Hydrodynamic damping acts on
// the relative velocity in the body frame, per axis: -(D_l + D_q |v_r,i|) v_r,i.
//
// Added mass differs per body axis while Bullet holds one scalar mass m. We scale each body-frame force
// component by m / (m + m_a,i) before handing it to Bullet, so Bullet's F/m is exactly F_i/(m + m_a,i):
// no last-step accelerations (which make simulators unstable), no averaging over axes. Neglected: the
// added-mass Coriolis terms and the current's Froude-Krylov force (slowly varying currents).
//
// Attitude is yaw and pitch with roll held at zero (REMUS-class vehicles are hydrostatically stable in
// roll). The attitude loop is a first-order lag on the commanded yaw and pitch rates, integrated
// exactly, and the orientation is set on the Bullet body each sub-step (its angular factor is zero, so
// contacts never spin it).
//
// Thread safety: one instance per thread. The shared BulletTerrain is immutable and may be shared.

#include <functional>
#include <memory>

#include "auvlab/common/math.h"
#include "auvlab/scene/scene_types.h"
#include "auvlab/world/mesh.h"

namespace auvlab {

/// A static triangle-mesh seabed for Bullet (btBvhTriangleMeshShape), built once and shared.
class BulletTerrain;
std::shared_ptr<const BulletTerrain> makeBulletTerrain(std::shared_ptr<const TriangleMesh> mesh_W);

/// What the execution layer sends to the vehicle each decision step.
struct ActuatorCommand {
  double thrust_n = 0.0;      // along body x
  double yaw_rate_rps = 0.0;  // commanded yaw rate, rad/s
  double pitch_rate_rps = 0.0;
};

struct VehicleState {
  Vec3 p_W = Vec3::Zero();  // centre of mass, world
  Vec3 v_W = Vec3::Zero();  // inertial velocity v_a
  double yaw = 0.0;
  double pitch = 0.0;
  double yaw_rate = 0.0;
  double pitch_rate = 0.0;

  Mat3 R_WB() const { return rotationFromYawPitch(yaw, pitch); }
  Iso3 X_WB() const { return makePose(p_W, R_WB()); }
};

class VehicleDynamics {
 public:
  VehicleDynamics(const AuvConfig& config, std::shared_ptr<const BulletTerrain> terrain, double physics_dt);
  ~VehicleDynamics();
  VehicleDynamics(const VehicleDynamics&) = delete;
  VehicleDynamics& operator=(const VehicleDynamics&) = delete;

  void reset(const Vec3& p_W, double yaw, double pitch);
  /// Puts the vehicle in a full state (pose, velocity, attitude rates): the supervisor's predictor.
  void setState(const VehicleState& state);

  /// Advances by dt seconds in sub-steps of physics_dt. `current_W(p)` is the ambient flow at p;
  /// f_d_W is the disturbance force held over the step.
  void step(const ActuatorCommand& command, double dt, const std::function<Vec3(const Vec3&)>& current_W,
            const Vec3& f_d_W);

  const VehicleState& state() const { return state_; }
  /// Effective mass per body axis, m + m_a,i.
  Vec3 effectiveMass() const;
  /// Hydrodynamic force in the body frame for a body-frame relative velocity.
  Vec3 dampingForce(const Vec3& v_r_B) const;
  /// Drag along body x at surge speed u (the surge autopilot's feed-forward).
  double surgeDrag(double u) const;
  /// Analytic terminal surge speed under constant thrust T in still water.
  double terminalSpeed(double thrust_n) const;
  /// Bullet reports contact between the hull and the seabed at the current state.
  bool bulletContact() const;

  const AuvConfig& config() const { return config_; }

 private:
  struct Bullet;
  AuvConfig config_;
  double physics_dt_;
  std::shared_ptr<const BulletTerrain> terrain_;
  std::unique_ptr<Bullet> bt_;
  VehicleState state_;
};

}  // namespace auvlab
