#pragma once
// OMPL geometric planners in a 3-D state space over the scene's workspace. The vehicle is planned for
// as a sphere of radius (hull half-length + margin), so every state and motion that OMPL accepts keeps
// the hull at least `margin_m` from everything. Validity is FCL collide() of that sphere (fast:
// over a million checks per second); motions are checked exactly as swept spheres (capsules), not by
// sampling. The optimization objective is path length plus `clearance_weight` times the integral of
// 1 / (clearance + 0.1 m) along the path.
//
// Algorithms (alias: paper; kOmplPlanners below lists them once, and ompl_plugin.cpp registers them):
//   rrtconnect        Kuffner and LaValle, "RRT-Connect: An efficient approach to single-query path
//                     planning", ICRA 2000.
//   rrtstar           Karaman and Frazzoli, "Sampling-based algorithms for optimal motion planning",
//                     IJRR 30(7), 2011.
//   prmstar           Karaman and Frazzoli 2011 (PRM*).
//   bitstar           Gammell, Srinivasa and Barfoot, "Batch Informed Trees (BIT*)", ICRA 2015.
//   informed_rrtstar  Gammell, Srinivasa and Barfoot, "Informed RRT*", IROS 2014.
//
// Determinism: samplers are seeded from the request's seed; OMPL's planners keep a few generators of
// their own, seeded from OMPL's process-wide seed (fixed when the plugin loads), so a run repeats
// exactly in a fresh process.
//
// Thread safety: one instance per thread (it owns its collision world clone).

#include <memory>
#include <string>

#include "auvlab/plugin_api/planner.h"
#include "auvlab/plugin_api/typed_params.h"

namespace auvlab::ompl_plugin {

enum class OmplAlgorithm { RrtConnect, RrtStar, PrmStar, BitStar, InformedRrtStar };

/// One planner of the plugin: its alias, its description and the OMPL algorithm it runs.
struct OmplPlannerInfo {
  const char* alias;
  const char* description;
  OmplAlgorithm algorithm;
};
/// The planners, in the order `auvlab plugins` lists them: the one list of their aliases.
inline constexpr OmplPlannerInfo kOmplPlanners[] = {
    {"rrtconnect", "OMPL RRT-Connect (Kuffner and LaValle 2000)", OmplAlgorithm::RrtConnect},
    {"rrtstar", "OMPL RRT* (Karaman and Frazzoli 2011)", OmplAlgorithm::RrtStar},
    {"prmstar", "OMPL PRM* (Karaman and Frazzoli 2011)", OmplAlgorithm::PrmStar},
    {"bitstar", "OMPL BIT* (Gammell et al. 2015)", OmplAlgorithm::BitStar},
    {"informed_rrtstar", "OMPL Informed RRT* (Gammell et al. 2014)", OmplAlgorithm::InformedRrtStar},
};
/// The alias of `algorithm` in kOmplPlanners.
const char* aliasOf(OmplAlgorithm algorithm);

struct OmplPlannerParams {
  OmplAlgorithm algorithm = OmplAlgorithm::RrtConnect;
  double margin_m = 1.0;
  double clearance_weight = 1.0;
  double clearance_cap_m = 10.0;  // clearance beyond this adds nothing to the objective
  double range_m = 0.0;           // RRT extension length; 0 lets OMPL choose
  double goal_bias = 0.05;
  long samples_per_batch = 100;  // BIT*
  bool simplify = true;
};
/// The parameters an algorithm declares (config/describe.h): the tree planners' extension too, BIT*'s
/// batch size.
template <class V>
void describe(V& v, OmplPlannerParams& p) {
  v.field("margin_m", p.margin_m,
          {.min = 0.0, .max = 20.0, .doc = "clearance kept between the hull and everything"});
  v.field("clearance_weight", p.clearance_weight,
          {.min = 0.0, .max = 100.0, .doc = "weight of the clearance term in the objective"});
  v.field("simplify", p.simplify, {.doc = "shortcut and smooth the solution path"});
  if (p.algorithm != OmplAlgorithm::PrmStar && p.algorithm != OmplAlgorithm::BitStar) {
    v.field("range_m", p.range_m, {.min = 0.0, .max = 1000.0, .doc = "extension length (0: OMPL's default)"});
    v.field("goal_bias", p.goal_bias, {.min = 0.0, .max = 1.0, .doc = "probability of sampling the goal"});
  }
  if (p.algorithm == OmplAlgorithm::BitStar)
    v.field("samples_per_batch", p.samples_per_batch, {.min = 1, .max = 100000, .doc = "samples per batch"});
}

std::vector<ParamDecl> declaredParams(OmplAlgorithm algorithm);
OmplPlannerParams paramsFrom(OmplAlgorithm algorithm, const ParamSet& p);

class OmplPlanner final : public Planner {
 public:
  OmplPlanner(std::shared_ptr<const SceneAssets> assets, OmplPlannerParams params);
  ~OmplPlanner() override;
  std::string name() const override { return aliasOf(params_.algorithm); }
  PlanResult plan(const PlanningRequest& request) override;
  double clearanceRadius() const override { return radius_; }

 private:
  struct Impl;
  std::shared_ptr<const SceneAssets> assets_;
  OmplPlannerParams params_;
  double radius_ = 1.0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvlab::ompl_plugin
