// Vehicle dynamics in Bullet against closed-form results.
#include <gtest/gtest.h>

#include <cmath>

#include "auvlab/world/vehicle.h"

using namespace auvlab;

namespace {
const auto kStill = [](const Vec3&) { return Vec3::Zero(); };
}

TEST(VehicleDynamics, TerminalSpeedUnderConstantThrustMatchesAnalyticValue) {
  AuvConfig c;
  VehicleDynamics v(c, nullptr, 0.05);
  for (double thrust : {2.0, 6.0, 12.0}) {
    v.reset(Vec3::Zero(), 0.3, 0.0);
    ActuatorCommand cmd;
    cmd.thrust_n = thrust;
    for (int i = 0; i < 300; ++i) v.step(cmd, 0.5, kStill, Vec3::Zero());  // 150 s >> the time constant
    const double u = v.state().v_W.norm();
    const double expected = v.terminalSpeed(thrust);
    // d_q u^2 + d_l u = T
    EXPECT_NEAR(c.quadratic_damping_kgpm.x() * expected * expected + c.linear_damping_nspm.x() * expected,
                thrust, 1e-9);
    EXPECT_NEAR(u, expected, 1e-6 * expected) << "thrust " << thrust;
    // It moves along its heading.
    EXPECT_NEAR(std::atan2(v.state().v_W.y(), v.state().v_W.x()), 0.3, 1e-9);
  }
}

TEST(VehicleDynamics, AddedMassActsPerAxis) {
  // From rest with no damping, a force along body y (sway) accelerates at F / (m + m_a,y), one along
  // body x at F / (m + m_a,x): the scaling is exact, not averaged.
  AuvConfig c;
  c.linear_damping_nspm.setZero();
  c.quadratic_damping_kgpm.setZero();
  VehicleDynamics v(c, nullptr, 0.01);
  v.reset(Vec3::Zero(), 0.0, 0.0);
  v.step(ActuatorCommand{}, 1.0, kStill, Vec3(0, 10.0, 0));
  EXPECT_NEAR(v.state().v_W.y(), 10.0 / (c.mass_kg + c.added_mass_kg.y()), 1e-9);
  v.reset(Vec3::Zero(), 0.0, 0.0);
  ActuatorCommand push;
  push.thrust_n = 10.0;
  v.step(push, 1.0, kStill, Vec3::Zero());
  EXPECT_NEAR(v.state().v_W.x(), 10.0 / (c.mass_kg + c.added_mass_kg.x()), 1e-9);
}

TEST(VehicleDynamics, DriftsWithTheCurrent) {
  // No thrust: damping acts on v_r = v_a - v_c, so the vehicle ends up moving with the water (Eq. 3).
  AuvConfig c;
  VehicleDynamics v(c, nullptr, 0.1);
  v.reset(Vec3::Zero(), 1.0, 0.0);
  const Vec3 flow(0.3, -0.1, 0.02);
  for (int i = 0; i < 400; ++i)
    v.step(
        ActuatorCommand{}, 0.5, [&](const Vec3&) -> const Vec3& { return flow; }, Vec3::Zero());
  EXPECT_LT((v.state().v_W - flow).norm(), 1e-4);
}

TEST(VehicleDynamics, AttitudeRatesFollowCommandsWithinLimits) {
  AuvConfig c;
  c.attitude_time_constant_s = 0.5;
  VehicleDynamics v(c, nullptr, 0.1);
  v.reset(Vec3::Zero(), 0.0, 0.0);
  ActuatorCommand turn;
  turn.yaw_rate_rps = 0.2;
  turn.pitch_rate_rps = 0.3;
  for (int i = 0; i < 20; ++i) v.step(turn, 0.5, kStill, Vec3::Zero());
  EXPECT_NEAR(v.state().yaw_rate, 0.2, 1e-6);
  // Pitch saturates at its limit and its rate stops.
  EXPECT_NEAR(v.state().pitch, c.max_pitch_deg * kDegToRad, 1e-12);
  EXPECT_EQ(v.state().pitch_rate, 0.0);
  // Yaw after 10 s of a first-order lag: 0.2 (T - tau (1 - e^{-T/tau})).
  const double T = 10.0, tau = 0.5;
  EXPECT_NEAR(wrapAngle(v.state().yaw - 0.2 * (T - tau * (1 - std::exp(-T / tau)))), 0.0, 1e-9);
}

TEST(VehicleDynamics, NeutralBuoyancyHoldsDepthAndGravityModeSinksOrRises) {
  AuvConfig c;
  VehicleDynamics neutral(c, nullptr, 0.1);
  neutral.reset(Vec3(0, 0, -20), 0, 0);
  for (int i = 0; i < 100; ++i) neutral.step(ActuatorCommand{}, 0.5, kStill, Vec3::Zero());
  EXPECT_NEAR(neutral.state().p_W.z(), -20.0, 1e-9);
  c.buoyancy = Buoyancy::Gravity;
  c.buoyancy_n = 306.0;  // REMUS 100: 6.9 N positively buoyant
  VehicleDynamics heavy(c, nullptr, 0.1);
  heavy.reset(Vec3(0, 0, -20), 0, 0);
  for (int i = 0; i < 100; ++i) heavy.step(ActuatorCommand{}, 0.5, kStill, Vec3::Zero());
  EXPECT_GT(heavy.state().p_W.z(), -20.0);
}
