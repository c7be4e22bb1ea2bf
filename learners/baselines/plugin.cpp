// Registers the baseline learners: ppo, pdqn, mpdqn, sac, ddpg, trpo, ac, dqn.
#include "auvlab/plugin/registry.h"
#include "baselines.h"

AUVLAB_PLUGIN_LIBRARY(registrar,
                      "agent:dqn agent:mpdqn agent:pdqn agent:ddpg agent:ppo agent:sac agent:trpo agent:ac") {
  for (const auto& b : auvlab::learning::baselines()) {
    auto make = b.make;
    registrar.addAgent(b.alias, "0.1", b.description, b.params(),
                       [make](const auvlab::AgentContext& ctx) -> std::unique_ptr<auvlab::Agent> {
                         return make(auvlab::presetLayout(ctx.assets->scene().observation.preset),
                                     ctx.params);
                       });
  }
}
