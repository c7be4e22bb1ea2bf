// Potential-field pursuit: the nearest uncaptured target attracts, every sensed obstacle and the seabed
// repel, and the vehicle steers along the sum. An example of an agent plugin built outside auvlab's
// tree (README.md beside this file); a useful classical baseline between greedy pursuit, which ignores
// obstacles, and a planner.
//
// O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots", IJRR 5(1), 1986: the
// repulsive potential U = 1/2 k (1/d - 1/d0)^2 inside the influence distance d0, whose gradient is
// k (1/d - 1/d0) / d^2 along the direction away from the nearest point.
//
// Thread safety: one instance per environment and thread, as every Agent.
#include <algorithm>
#include <cmath>

#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/plugin_api/typed_params.h"

namespace {
using auvlab::Vec3;

/// What the library provides: one agent, by this alias (AUVLAB_PLUGIN_LIBRARY below).
constexpr const char* kAgents[] = {"potential_field"};

struct PotentialFieldParams {
  double repulsion_gain = 400.0;  // k, m^3: the repulsion at d = d0 / 2 is k / d^2 / d0
  double influence_m = 20.0;      // d0: obstacles farther away do not repel
  double lookahead_m = 20.0;      // the steering goal lies this far along the field's direction
  double slow_clearance_m = 6.0;  // below this clearance the speed set-point drops (to half at 0)
};
/// The parameters, listed once (auvlab/plugin_api/typed_params.h): their declarations and their reading.
template <class V>
void describe(V& v, PotentialFieldParams& p) {
  v.field("repulsion_gain", p.repulsion_gain,
          {.min = 0.0, .max = 1e6, .unit = "m^3", .doc = "k of the repulsive potential"});
  v.field("influence_m", p.influence_m,
          {.min = 1.0, .max = 200.0, .unit = "m", .doc = "obstacles farther than this do not repel"});
  v.field("lookahead_m", p.lookahead_m,
          {.min = 1.0, .max = 200.0, .unit = "m", .doc = "distance to the steering goal"});
  v.field("slow_clearance_m", p.slow_clearance_m,
          {.min = 0.0,
           .max = 100.0,
           .unit = "m",
           .doc = "below this clearance the speed drops, to half at contact"});
}

class PotentialFieldAgent final : public auvlab::Agent {
 public:
  explicit PotentialFieldAgent(const PotentialFieldParams& p) : p_(p) {}
  std::string name() const override { return kAgents[0]; }

  auvlab::HybridAction act(const auvlab::AgentView& env) override {
    const int j = env.nearestTarget();
    const Vec3 p_WB = env.vehicle().p_W;
    if (j < 0) return auvlab::steerToward(env, p_WB + env.vehicle().R_WB().col(0), 0.0);
    const Vec3 to_target = env.sensedTarget(j) - p_WB;
    Vec3 direction = to_target.normalized();  // attraction: unit length, whatever the distance
    const auvlab::Surroundings& s = env.surroundings();
    direction += repulsion(env, s.seabed);
    for (const auto& o : s.obstacles) direction += repulsion(env, o);
    if (direction.norm() < 1e-9) direction = to_target.normalized();
    const double clearance = s.clearance();
    const double speed = clearance >= p_.slow_clearance_m ? 1.0 : 0.5 + 0.5 * clearance / p_.slow_clearance_m;
    return auvlab::steerToward(env, p_WB + p_.lookahead_m * direction.normalized(), speed);
  }

 private:
  /// Khatib's repulsive gradient from one sensed proximity (zero beyond the influence distance).
  Vec3 repulsion(const auvlab::AgentView& env, const auvlab::Proximity& near) const {
    if (!near.found() || near.distance >= p_.influence_m) return Vec3::Zero();
    const Vec3 away = near.p_W_query - env.sensedPoint(near.p_W_object);
    if (away.norm() < 1e-9) return Vec3::Zero();
    const double d = std::max(near.distance, 0.5);
    return p_.repulsion_gain * (1.0 / d - 1.0 / p_.influence_m) / (d * d) * away.normalized();
  }

  PotentialFieldParams p_;
};
}  // namespace

AUVLAB_PLUGIN_LIBRARY(registrar, auvlab::PluginKind::Agent, kAgents) {
  registrar.addAgent(
      kAgents[0], "1.0",
      "pursuit of the nearest target with Khatib's obstacle repulsion from the sensed clearances (example "
      "plugin)",
      auvlab::declareParams(PotentialFieldParams{}),
      [](const auvlab::AgentContext& ctx) -> std::unique_ptr<auvlab::Agent> {
        return std::make_unique<PotentialFieldAgent>(auvlab::readParams<PotentialFieldParams>(ctx.params));
      });
}
