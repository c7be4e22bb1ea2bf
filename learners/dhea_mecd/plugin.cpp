// Registers the DHEA-MECD learner under one alias per preset (dhea_mecd_learner.h: kPresets): the
// tuned default, the paper configuration and the ablations; docs/dhea-mecd.md lists them.
#include "auvlab/plugin_api/registry.h"
#include "dhea_mecd_learner.h"

AUVLAB_PLUGIN_LIBRARY(registrar, auvlab::PluginKind::Learner, auvlab::dhea::kPresets) {
  for (const auvlab::dhea::DheaPreset& preset : auvlab::dhea::kPresets) {
    const std::string alias = preset.alias;
    registrar.addLearner(alias, "0.2", preset.description, auvlab::dhea::declaredParams(alias),
                         [alias](const auvlab::LearnerContext& ctx) -> std::unique_ptr<auvlab::Learner> {
                           return std::make_unique<auvlab::dhea::DheaMecdLearner>(ctx.layout, ctx.params,
                                                                                  alias);
                         });
  }
}
