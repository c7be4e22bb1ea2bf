#pragma once
// The planning role: a geometric path for the vehicle between two positions in a scene's world, within
// a time or an iteration budget. Planners are plugins (planners/ holds the OMPL ones); the tracking agent and
// the supervisor use them through this interface only.
//
// Thread safety: a Planner owns its collision world clone; one thread at a time.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/common/math.h"
#include "auvlab/plugin_api/params.h"
#include "auvlab/world/scene_assets.h"

namespace auvlab {

struct PlanningRequest {
  Vec3 start_W = Vec3::Zero();
  Vec3 goal_W = Vec3::Zero();
  double time_budget_s = 1.0;
  // > 0: the budget is this many planner iterations instead of time_budget_s (and the simplification's
  // a tenth of it), so a seeded plan repeats exactly however loaded the machine is.
  std::uint64_t iteration_budget = 0;
  double time_s = 0.0;  // scene time: moving obstacles are placed where they are then
  std::uint64_t seed = 1;
  bool stop_at_first_solution = false;  // optimizing planners otherwise use the whole budget
};

struct PlanResult {
  bool solved = false;  // an exact solution reaching the goal
  std::vector<Vec3> path_W;
  double planning_time_s = 0.0;
  double first_solution_time_s = -1.0;  // -1: none found
  double length_m = 0.0;
  double min_clearance_m = 0.0;  // of the hull sphere along the path (sampled finer than the margin)
  long validity_checks = 0;
  std::string status;
  std::vector<double> solution_costs;  // objective cost of each improved solution, in order (optimizers)
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual PlanResult plan(const PlanningRequest& request) = 0;
  /// Radius of the sphere the planner keeps collision-free: hull half-length plus the margin.
  virtual double clearanceRadius() const = 0;
};

/// What a planner factory receives.
struct PlannerContext {
  std::shared_ptr<const SceneAssets> assets;
  ParamSet params;
};

/// Length of a polyline.
double pathLength(const std::vector<Vec3>& path);
/// Smallest clearance of a sphere of `radius` along `path`, sampled every `resolution` metres, by FCL
/// queries on `world` (query `query` must be that sphere). Used for stats and by the tests.
double pathClearance(const CollisionWorld& world, int query, const std::vector<Vec3>& path,
                     double resolution);

}  // namespace auvlab
