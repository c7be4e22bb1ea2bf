// A minimal agent plugin for the plugin tests: always holds, with one declared parameter.
#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/registry.h"

namespace {
class HoldAgent final : public auvlab::Agent {
 public:
  explicit HoldAgent(double level) : level_(level) {}
  std::string name() const override { return "test_hold"; }
  auvlab::HybridAction act(const auvlab::AgentView&) override {
    auvlab::HybridAction a;
    a.c[0] = level_;
    return a;
  }

 private:
  double level_;
};
}  // namespace

AUVLAB_PLUGIN_LIBRARY(registrar, "agent:test_hold") {
  registrar.addAgent("test_hold", "0.1", "holds course (plugin test)",
                     {auvlab::ParamDecl::real("level", 0.5, 0.0, 1.0, "an unused level")},
                     [](const auvlab::AgentContext& ctx) -> std::unique_ptr<auvlab::Agent> {
                       return std::make_unique<HoldAgent>(ctx.params.real("level"));
                     });
}
