// Registers the DHEA-MECD learner under the alias dhea_mecd.
#include "auvlab/plugin/registry.h"
#include "dhea_mecd_learner.h"

AUVLAB_PLUGIN_LIBRARY(registrar) {
  registrar.addAgent(
      "dhea_mecd", "0.1", "DHEA-MECD (double-head encoder-attention, multi-expert decision)",
      auvlab::dhea::declaredParams(), [](const auvlab::AgentContext& ctx) -> std::unique_ptr<auvlab::Agent> {
        const auvlab::ObservationLayout layout = auvlab::presetLayout(ctx.assets->scene().observation.preset);
        return std::make_unique<auvlab::dhea::DheaMecdLearner>(layout, ctx.params);
      });
}
