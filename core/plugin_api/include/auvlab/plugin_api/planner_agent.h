#pragma once
// A planner as a tracking agent: it plans a path to the nearest uncaptured target, replans when the
// target has moved enough or the path has become invalid, and follows the path with a pure-pursuit
// controller that emits the same hybrid actions a learner emits.

#include <memory>
#include <vector>

#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/planner.h"

namespace auvlab {

struct PathFollowerParams {
  double lookahead_m = 6.0;        // pursue the path point this far ahead of the closest point
  double replan_distance_m = 8.0;  // replan when the target is this far from the path's end
  double plan_time_s = 0.1;
  std::uint64_t plan_iterations = 0;  // > 0: the plan's budget in iterations instead of plan_time_s
  int validity_check_interval = 5;    // steps between re-checks of the remaining path
};

/// Pure pursuit along a polyline: the point `lookahead` metres past the closest point to p.
class PathFollower {
 public:
  void setPath(std::vector<Vec3> path) {
    path_ = std::move(path);
    progress_ = 0;
  }
  bool empty() const { return path_.empty(); }
  const std::vector<Vec3>& path() const { return path_; }
  /// Advances the progress index and returns the lookahead point.
  Vec3 lookahead(const Vec3& p_W, double lookahead_m);
  /// True when the remaining path (from the progress index) touches anything for a sphere of radius r.
  bool blocked(const CollisionWorld& world, const Vec3& p_W, double radius) const;
  bool finished(const Vec3& p_W, double tolerance) const;

 private:
  std::vector<Vec3> path_;
  std::size_t progress_ = 0;
};

class PlannerTrackingAgent final : public Agent {
 public:
  PlannerTrackingAgent(std::unique_ptr<Planner> planner, PathFollowerParams params);
  std::string name() const override { return planner_->name(); }
  void beginEpisode(const AgentView& env, std::uint64_t seed) override;
  HybridAction act(const AgentView& env) override;

  static std::vector<ParamDecl> declaredParams();
  static PathFollowerParams fromParams(const ParamSet& params);

 private:
  std::unique_ptr<Planner> planner_;
  PathFollowerParams params_;
  PathFollower follower_;
  std::uint64_t seed_ = 0;
  int plans_ = 0;
  int steps_since_check_ = 0;
};

}  // namespace auvlab
