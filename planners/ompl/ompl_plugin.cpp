// Registers the OMPL planners under their aliases (see ompl_planner.h for the papers).
#include "auvlab/plugin_api/registry.h"
#include "ompl_planner.h"

using namespace auvlab;

AUVLAB_PLUGIN_LIBRARY(
    registrar,
    "planner:rrtconnect planner:rrtstar planner:prmstar planner:bitstar planner:informed_rrtstar") {
  const struct {
    const char* alias;
    const char* description;
  } planners[] = {
      {"rrtconnect", "OMPL RRT-Connect (Kuffner and LaValle 2000)"},
      {"rrtstar", "OMPL RRT* (Karaman and Frazzoli 2011)"},
      {"prmstar", "OMPL PRM* (Karaman and Frazzoli 2011)"},
      {"bitstar", "OMPL BIT* (Gammell et al. 2015)"},
      {"informed_rrtstar", "OMPL Informed RRT* (Gammell et al. 2014)"},
  };
  for (const auto& p : planners) {
    const std::string alias = p.alias;
    registrar.addPlanner(alias, "1.5.2", p.description, ompl_plugin::declaredParams(alias),
                         [alias](const PlannerContext& ctx) -> std::unique_ptr<Planner> {
                           return std::make_unique<ompl_plugin::OmplPlanner>(
                               ctx.assets, ompl_plugin::paramsFrom(alias, ctx.params));
                         });
  }
}
