// Registers the OMPL planners of ompl_planner.h's kOmplPlanners under their aliases (see ompl_planner.h
// for the papers).
#include "auvlab/plugin_api/registry.h"
#include "ompl_planner.h"

using namespace auvlab;

AUVLAB_PLUGIN_LIBRARY(registrar, PluginKind::Planner, ompl_plugin::kOmplPlanners) {
  for (const ompl_plugin::OmplPlannerInfo& p : ompl_plugin::kOmplPlanners) {
    const ompl_plugin::OmplAlgorithm algorithm = p.algorithm;
    registrar.addPlanner(p.alias, "1.5.2", p.description, ompl_plugin::declaredParams(algorithm),
                         [algorithm](const PlannerContext& ctx) -> std::unique_ptr<Planner> {
                           return std::make_unique<ompl_plugin::OmplPlanner>(
                               ctx.assets, ompl_plugin::paramsFrom(algorithm, ctx.params));
                         });
  }
}
