// Registers the DHEA-MECD learner under one alias per preset (dhea_mecd_learner.h: presets()): the
// tuned default, the paper configuration and the ablations; docs/dhea-mecd.md lists them.
#include "auvlab/plugin_api/registry.h"
#include "dhea_mecd_learner.h"

AUVLAB_PLUGIN_LIBRARY(registrar,
                      "learner:dhea_mecd learner:dhea_mecd_paper learner:dhea_single learner:dhea_flat "
                      "learner:dhea_paper_eps_step") {
  for (const auvlab::dhea::DheaPreset& preset : auvlab::dhea::presets()) {
    const std::string alias = preset.alias;
    registrar.addLearner(alias, "0.2", preset.description, auvlab::dhea::declaredParams(alias),
                         [alias](const auvlab::LearnerContext& ctx) -> std::unique_ptr<auvlab::Learner> {
                           return std::make_unique<auvlab::dhea::DheaMecdLearner>(ctx.layout, ctx.params,
                                                                                  alias);
                         });
  }
}
