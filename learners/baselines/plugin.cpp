// Registers the baseline learners of baselines.h's kBaselines: ppo, pdqn, mpdqn, sac, ddpg, trpo, ac, dqn.
#include "auvlab/plugin_api/registry.h"
#include "baselines.h"
#include "torch_learner.h"

AUVLAB_PLUGIN_LIBRARY(registrar, auvlab::PluginKind::Learner, auvlab::learning::kBaselines) {
  for (const auvlab::learning::BaselineInfo& b : auvlab::learning::kBaselines)
    registrar.addLearner(b.alias, "0.1", b.description, b.params(),
                         [&b](const auvlab::LearnerContext& ctx) -> std::unique_ptr<auvlab::Learner> {
                           return auvlab::learning::buildSeeded(
                               static_cast<std::uint64_t>(ctx.params.integer("seed")),
                               [&] { return b.make(ctx.layout, ctx.params); });
                         });
}
