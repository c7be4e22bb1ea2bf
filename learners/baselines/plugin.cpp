// Registers the baseline learners: ppo, pdqn, mpdqn, sac, ddpg, trpo, ac, dqn.
#include "auvlab/plugin_api/registry.h"
#include "baselines.h"
#include "torch_learner.h"

AUVLAB_PLUGIN_LIBRARY(
    registrar,
    "learner:dqn learner:mpdqn learner:pdqn learner:ddpg learner:ppo learner:sac learner:trpo "
    "learner:ac") {
  for (const auto& b : auvlab::learning::baselines()) {
    auto make = b.make;
    registrar.addLearner(b.alias, "0.1", b.description, b.params(),
                         [make](const auvlab::LearnerContext& ctx) -> std::unique_ptr<auvlab::Learner> {
                           return auvlab::learning::buildSeeded(
                               static_cast<std::uint64_t>(ctx.params.integer("seed")),
                               [&] { return make(ctx.layout, ctx.params); });
                         });
  }
}
