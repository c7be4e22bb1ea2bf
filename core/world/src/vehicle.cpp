#include "auvlab/world/vehicle.h"

#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>

#include "auvlab/world/bullet_conversions.h"

namespace auvlab {

namespace {
using bullet::fromBt;
using bullet::toBt;
constexpr double kGravity = 9.81;
}  // namespace

class BulletTerrain {
 public:
  explicit BulletTerrain(std::shared_ptr<const TriangleMesh> mesh) : mesh_(std::move(mesh)) {
    indices_.reserve(mesh_->triangles.size() * 3);
    for (const auto& t : mesh_->triangles)
      for (int k = 0; k < 3; ++k) indices_.push_back(t[k]);
    vertices_.reserve(mesh_->vertices.size() * 3);
    for (const auto& v : mesh_->vertices)
      for (int k = 0; k < 3; ++k) vertices_.push_back(v[k]);
    array_ = std::make_unique<btTriangleIndexVertexArray>(
        static_cast<int>(mesh_->triangles.size()), indices_.data(), 3 * static_cast<int>(sizeof(int)),
        static_cast<int>(mesh_->vertices.size()), vertices_.data(), 3 * static_cast<int>(sizeof(btScalar)));
    shape_ = std::make_unique<btBvhTriangleMeshShape>(array_.get(), true);
  }
  btCollisionShape* shape() const { return shape_.get(); }

 private:
  std::shared_ptr<const TriangleMesh> mesh_;
  std::vector<int> indices_;
  std::vector<btScalar> vertices_;
  std::unique_ptr<btTriangleIndexVertexArray> array_;
  std::unique_ptr<btBvhTriangleMeshShape> shape_;
};

std::shared_ptr<const BulletTerrain> makeBulletTerrain(std::shared_ptr<const TriangleMesh> mesh_W) {
  return std::make_shared<const BulletTerrain>(std::move(mesh_W));
}

struct VehicleDynamics::Bullet {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::unique_ptr<btCollisionShape> hull;
  std::unique_ptr<btRigidBody> body;
  std::unique_ptr<btCollisionObject> seabed;
};

VehicleDynamics::VehicleDynamics(const AuvConfig& config, std::shared_ptr<const BulletTerrain> terrain,
                                 double physics_dt)
    : config_(config),
      physics_dt_(physics_dt),
      terrain_(std::move(terrain)),
      bt_(std::make_unique<Bullet>()) {
  bt_->world.setGravity(btVector3(0, 0, 0));  // weight and buoyancy are applied with the added-mass scaling
  if (config.shape.type == HullShape::Capsule) {
    // Bullet's capsule "height" is the cylindrical part; ours is tip to tip.
    bt_->hull = std::make_unique<btCapsuleShapeX>(config.shape.radius_m,
                                                  config.shape.length_m - 2 * config.shape.radius_m);
  } else {
    bt_->hull = std::make_unique<btBoxShape>(toBt(config.shape.size / 2.0));
  }
  btRigidBody::btRigidBodyConstructionInfo info(config.mass_kg, nullptr, bt_->hull.get(),
                                                toBt(config.inertia_kgm2));
  info.m_linearDamping = 0;
  info.m_angularDamping = 0;
  info.m_friction = 0.5;
  info.m_restitution = 0;
  bt_->body = std::make_unique<btRigidBody>(info);
  bt_->body->setActivationState(DISABLE_DEACTIVATION);
  bt_->body->setAngularFactor(0.0);
  bt_->world.addRigidBody(bt_->body.get());
  if (terrain_) {
    bt_->seabed = std::make_unique<btCollisionObject>();
    bt_->seabed->setCollisionShape(terrain_->shape());
    // Bullet reports seabed contacts (the cross-check with FCL) but does not push the hull back: FCL is
    // the judge of collision, and a hull held off the seabed by contact forces would never register one.
    bt_->seabed->setCollisionFlags(bt_->seabed->getCollisionFlags() |
                                   btCollisionObject::CF_NO_CONTACT_RESPONSE);
    bt_->world.addCollisionObject(bt_->seabed.get());
  }
  reset(Vec3::Zero(), 0, 0);
}

VehicleDynamics::~VehicleDynamics() {
  if (bt_->seabed) bt_->world.removeCollisionObject(bt_->seabed.get());
  bt_->world.removeRigidBody(bt_->body.get());
}

void VehicleDynamics::reset(const Vec3& p_W, double yaw, double pitch) {
  state_ = VehicleState{};
  state_.p_W = p_W;
  state_.yaw = yaw;
  state_.pitch = pitch;
  btTransform X;
  X.setOrigin(toBt(p_W));
  X.setRotation(toBt(Quat(state_.R_WB())));
  bt_->body->setCenterOfMassTransform(X);
  bt_->body->setLinearVelocity(btVector3(0, 0, 0));
  bt_->body->setAngularVelocity(btVector3(0, 0, 0));
  bt_->body->clearForces();
  bt_->world.getBroadphase()->resetPool(&bt_->dispatcher);
  bt_->solver.reset();  // the solver's random order seed: episodes stay independent of history
}

void VehicleDynamics::setState(const VehicleState& state) {
  reset(state.p_W, state.yaw, state.pitch);
  state_ = state;
  bt_->body->setLinearVelocity(toBt(state.v_W));
}

Vec3 VehicleDynamics::effectiveMass() const {
  return Vec3::Constant(config_.mass_kg) + config_.added_mass_kg;
}

Vec3 VehicleDynamics::dampingForce(const Vec3& v_r_B) const {
  const Vec3 lin = config_.linear_damping_nspm.cwiseProduct(v_r_B);
  const Vec3 quad = config_.quadratic_damping_kgpm.cwiseProduct(v_r_B.cwiseAbs().cwiseProduct(v_r_B));
  return -(lin + quad);
}

double VehicleDynamics::surgeDrag(double u) const {
  return config_.linear_damping_nspm.x() * u + config_.quadratic_damping_kgpm.x() * std::abs(u) * u;
}

double VehicleDynamics::terminalSpeed(double thrust_n) const {
  // d_q u^2 + d_l u - T = 0 for T >= 0.
  const double dl = config_.linear_damping_nspm.x(), dq = config_.quadratic_damping_kgpm.x();
  if (dq == 0.0) return thrust_n / dl;
  return (-dl + std::sqrt(dl * dl + 4.0 * dq * thrust_n)) / (2.0 * dq);
}

void VehicleDynamics::step(const ActuatorCommand& command, double dt,
                           const std::function<Vec3(const Vec3&)>& current_W, const Vec3& f_d_W) {
  const int substeps = std::max(1, static_cast<int>(std::lround(dt / physics_dt_)));
  const double h = dt / substeps;
  const double max_pitch = config_.max_pitch_deg * kDegToRad;
  const double tau = config_.attitude_time_constant_s;
  const double lag = tau > 0.0 ? 1.0 - std::exp(-h / tau) : 1.0;
  const Vec3 mass_scale = Vec3::Constant(config_.mass_kg).cwiseQuotient(effectiveMass());
  const double net_lift =
      config_.buoyancy == Buoyancy::Gravity ? config_.buoyancy_n - config_.mass_kg * kGravity : 0.0;

  for (int i = 0; i < substeps; ++i) {
    // Attitude: first-order rate loop, exact for a command held over the sub-step.
    // rate(t) = cmd + (rate0 - cmd) e^{-t/tau}, so the angle advances by cmd h + (rate0 - cmd) tau lag.
    const double yaw_step = command.yaw_rate_rps * h + (state_.yaw_rate - command.yaw_rate_rps) * tau * lag;
    const double pitch_step =
        command.pitch_rate_rps * h + (state_.pitch_rate - command.pitch_rate_rps) * tau * lag;
    state_.yaw_rate += (command.yaw_rate_rps - state_.yaw_rate) * lag;
    state_.pitch_rate += (command.pitch_rate_rps - state_.pitch_rate) * lag;
    state_.yaw = wrapAngle(state_.yaw + (tau > 0.0 ? yaw_step : command.yaw_rate_rps * h));
    state_.pitch = std::clamp(state_.pitch + (tau > 0.0 ? pitch_step : command.pitch_rate_rps * h),
                              -max_pitch, max_pitch);
    if (std::abs(state_.pitch) >= max_pitch && state_.pitch * state_.pitch_rate > 0) state_.pitch_rate = 0.0;
    const Mat3 R_WB = state_.R_WB();

    // Forces in the body frame, on the velocity relative to the water (Eq. 3-4).
    const Vec3 v_r_W = state_.v_W - current_W(state_.p_W);
    const Vec3 v_r_B = R_WB.transpose() * v_r_W;
    Vec3 f_B = Vec3(command.thrust_n, 0, 0) + dampingForce(v_r_B) +
               R_WB.transpose() * (f_d_W + Vec3(0, 0, net_lift));
    const Vec3 f_W = R_WB * f_B.cwiseProduct(mass_scale);

    btTransform X = bt_->body->getCenterOfMassTransform();
    X.setRotation(toBt(Quat(R_WB)));
    bt_->body->setCenterOfMassTransform(X);
    bt_->body->setAngularVelocity(btVector3(0, 0, 0));
    bt_->body->applyCentralForce(toBt(f_W));
    bt_->world.stepSimulation(h, 0);

    const btTransform& Y = bt_->body->getCenterOfMassTransform();
    state_.p_W = fromBt(Y.getOrigin());
    state_.v_W = fromBt(bt_->body->getLinearVelocity());
  }
}

bool VehicleDynamics::bulletContact() const {
  if (!bt_->seabed) return false;
  struct Callback : btCollisionWorld::ContactResultCallback {
    bool hit = false;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
      if (cp.getDistance() <= 0) hit = true;
      return 0;
    }
  } callback;
  bt_->world.contactPairTest(bt_->body.get(), bt_->seabed.get(), callback);
  return callback.hit;
}

}  // namespace auvlab
