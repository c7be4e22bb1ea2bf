// Registers the DHEA-MECD learner under two aliases: dhea_mecd (the tuned default) and dhea_mecd_paper
// (every element as the paper writes it; docs/dhea-mecd.md lists the departures).
#include "auvlab/plugin_api/registry.h"
#include "dhea_mecd_learner.h"

namespace {
void addVariant(auvlab::PluginRegistrar& registrar, const std::string& alias, const std::string& description,
                auvlab::dhea::Variant variant) {
  registrar.addLearner(alias, "0.2", description, auvlab::dhea::declaredParams(variant),
                       [alias](const auvlab::LearnerContext& ctx) -> std::unique_ptr<auvlab::Learner> {
                         return std::make_unique<auvlab::dhea::DheaMecdLearner>(ctx.layout, ctx.params,
                                                                                alias);
                       });
}
}  // namespace

AUVLAB_PLUGIN_LIBRARY(registrar, "learner:dhea_mecd learner:dhea_mecd_paper") {
  addVariant(registrar, "dhea_mecd",
             "DHEA-MECD, tuned (double-head encoder-attention, multi-expert decision)",
             auvlab::dhea::Variant::Tuned);
  addVariant(registrar, "dhea_mecd_paper",
             "DHEA-MECD exactly as the paper writes it (recurrent GRUs, Eq. 26, 32, 25)",
             auvlab::dhea::Variant::Paper);
}
