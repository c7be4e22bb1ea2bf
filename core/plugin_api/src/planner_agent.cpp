#include "auvlab/plugin_api/planner_agent.h"

#include <cmath>

#include "auvlab/plugin_api/typed_params.h"

namespace auvlab {

Vec3 PathFollower::lookahead(const Vec3& p, double lookahead_m) {
  if (path_.size() == 1) return path_[0];
  // Closest point on the remaining segments (progress never moves backward).
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_seg = progress_;
  double best_t = 0.0;
  for (std::size_t i = progress_; i + 1 < path_.size(); ++i) {
    const Vec3 d = path_[i + 1] - path_[i];
    const double len2 = std::max(d.squaredNorm(), 1e-12);
    const double t = std::clamp((p - path_[i]).dot(d) / len2, 0.0, 1.0);
    const double dist = (path_[i] + t * d - p).norm();
    if (dist < best) {
      best = dist;
      best_seg = i;
      best_t = t;
    }
  }
  progress_ = best_seg;
  // Walk lookahead_m along the path from the closest point.
  double remaining = lookahead_m;
  Vec3 point = path_[best_seg] + best_t * (path_[best_seg + 1] - path_[best_seg]);
  for (std::size_t i = best_seg; i + 1 < path_.size(); ++i) {
    const Vec3 to_end = path_[i + 1] - point;
    if (to_end.norm() >= remaining) return point + to_end.normalized() * remaining;
    remaining -= to_end.norm();
    point = path_[i + 1];
  }
  return path_.back();
}

bool PathFollower::blocked(const CollisionWorld& world, const Vec3& p, double radius) const {
  Vec3 from = p;
  for (std::size_t i = progress_ + 1; i < path_.size(); ++i) {
    if (world.sweptSphereInCollision(from, path_[i], radius)) return true;
    from = path_[i];
  }
  return false;
}

bool PathFollower::finished(const Vec3& p, double tolerance) const {
  return path_.empty() || (path_.back() - p).norm() < tolerance;
}

PlannerTrackingAgent::PlannerTrackingAgent(std::unique_ptr<Planner> planner, PathFollowerParams params)
    : planner_(std::move(planner)), params_(params) {}

/// The path follower's parameters (config/describe.h), which every planner run as an agent adds.
template <class V>
void describe(V& v, PathFollowerParams& f) {
  v.field("lookahead_m", f.lookahead_m,
          {.min = 0.5, .max = 100, .doc = "pure-pursuit lookahead along the path"});
  v.field("replan_distance_m", f.replan_distance_m,
          {.min = 0.5, .max = 1000, .doc = "replan when the target moved this far from the path end"});
  v.field("plan_time_s", f.plan_time_s, {.min = 0.001, .max = 60, .doc = "time budget of each plan"});
  v.field("plan_iterations", f.plan_iterations,
          {.min = 0,
           .max = 100000000,
           .doc = "> 0: each plan's budget in planner iterations instead of plan_time_s (seeded runs then "
                  "repeat exactly on any machine and load)"});
  v.field("validity_check_interval", f.validity_check_interval,
          {.min = 1, .max = 1000, .doc = "steps between re-checks of the remaining path"});
}

std::vector<ParamDecl> PlannerTrackingAgent::declaredParams() {
  return declareParams(PathFollowerParams{});
}

PathFollowerParams PlannerTrackingAgent::fromParams(const ParamSet& p) {
  return readParams<PathFollowerParams>(p);
}

void PlannerTrackingAgent::beginEpisode(const AgentView&, std::uint64_t seed) {
  seed_ = seed;
  plans_ = 0;
  steps_since_check_ = 0;
  follower_.setPath({});
}

HybridAction PlannerTrackingAgent::act(const AgentView& env) {
  const int j = env.nearestTarget();
  if (j < 0) return HybridAction{};
  const Vec3 goal = env.sensedTarget(j);
  const Vec3 p = env.vehicle().p_W;
  bool replan = follower_.empty() || (follower_.path().back() - goal).norm() > params_.replan_distance_m;
  if (!replan && ++steps_since_check_ >= params_.validity_check_interval) {
    steps_since_check_ = 0;
    replan = follower_.blocked(env.collision(), p, hullSweptRadius(env.scene().auv.shape));
  }
  if (replan) {
    PlanningRequest request;
    request.start_W = p;
    request.goal_W = goal;
    request.time_budget_s = params_.plan_time_s;
    request.iteration_budget = params_.plan_iterations;
    request.time_s = env.time();
    request.seed = Rng::derive(seed_, "plan/" + std::to_string(plans_++));
    request.stop_at_first_solution = true;
    const PlanResult result = planner_->plan(request);
    follower_.setPath(result.solved ? result.path_W : std::vector<Vec3>{});
  }
  if (follower_.empty()) return steerToward(env, goal);  // no plan: pursue directly
  return steerToward(env, follower_.lookahead(p, params_.lookahead_m));
}

}  // namespace auvlab
