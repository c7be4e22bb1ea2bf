#pragma once
// OMPL geometric planners in a 3-D state space over the scene's workspace. The vehicle is planned for
// as a sphere of radius (hull half-length + margin), so every state and motion that OMPL accepts keeps
// the hull at least `margin_m` from everything. Validity is FCL collide() of that sphere (fast:
// over a million checks per second); motions are checked exactly as swept spheres (capsules), not by
// sampling. The optimization objective is path length plus `clearance_weight` times the integral of
// 1 / (clearance + 0.1 m) along the path.
//
// Algorithms (alias: paper):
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

namespace auvlab::ompl_plugin {

struct OmplPlannerParams {
  std::string algorithm = "rrtconnect";
  double margin_m = 1.0;
  double clearance_weight = 1.0;
  double clearance_cap_m = 10.0;  // clearance beyond this adds nothing to the objective
  double range_m = 0.0;           // RRT extension length; 0 lets OMPL choose
  double goal_bias = 0.05;
  long samples_per_batch = 100;  // BIT*
  bool simplify = true;
};

std::vector<ParamDecl> declaredParams(const std::string& algorithm);
OmplPlannerParams paramsFrom(const std::string& algorithm, const ParamSet& p);

class OmplPlanner final : public Planner {
 public:
  OmplPlanner(std::shared_ptr<const SceneAssets> assets, OmplPlannerParams params);
  ~OmplPlanner() override;
  std::string name() const override { return params_.algorithm; }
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
