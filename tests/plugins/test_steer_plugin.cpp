// An agent plugin for the collision-regression tests (tests/run/test_regress.cpp): pure pursuit of the
// nearest target, alias `test_steer`. Built twice: as is, and with AUVLAB_TEST_STEER_CLOSER, the
// "changed build" of the same plugin that steers at the nearest obstacle whenever it senses one: a
// deliberate regression that a suite recorded with the first build must catch.
#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/registry.h"

namespace {
class SteerAgent final : public auvlab::Agent {
 public:
  std::string name() const override { return "test_steer"; }
  auvlab::HybridAction act(const auvlab::AgentView& env) override {
    const int j = env.nearestTarget();
    if (j < 0) return auvlab::HybridAction{};
    auvlab::Vec3 p_goal_W = env.sensedTarget(j);
#ifdef AUVLAB_TEST_STEER_CLOSER
    const auvlab::Surroundings& s = env.surroundings();
    if (!s.obstacles.empty() && s.obstacles.front().found()) p_goal_W = s.obstacles.front().p_W_object;
#endif
    return auvlab::steerToward(env, p_goal_W);
  }
};
}  // namespace

AUVLAB_PLUGIN_LIBRARY(registrar, "agent:test_steer") {
  registrar.addAgent("test_steer", "0.1", "pure pursuit of the nearest target (regression tests)", {},
                     [](const auvlab::AgentContext&) -> std::unique_ptr<auvlab::Agent> {
                       return std::make_unique<SteerAgent>();
                     });
}
