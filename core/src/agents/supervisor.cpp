#include "auvlab/agents/supervisor.h"

#include <cmath>

namespace auvlab {

struct SupervisedAgent::Predictor {
  Predictor(const SceneAssets& assets)
      // A coarser sub-step than the environment's (at most two per decision step) halves the cost of a
      // prediction; the margin absorbs the difference.
      : dynamics(assets.scene().auv, nullptr,
                 std::max(assets.scene().episode.physics_dt_s, 0.5 * assets.scene().episode.dt_s)),
        execution(assets.scene().auv),
        world(assets.makeCollisionWorld()) {
    const SceneConfig& s = assets.scene();
    Iso3 X_BS;
    CollisionShape hull = hullCollisionShape(s.auv.shape, &X_BS);
    hull.radius += s.supervisor.margin_m;
    if (hull.type == CollisionShape::Type::Box) hull.size += Vec3::Constant(2 * s.supervisor.margin_m);
    inflated_hull = world->addQuery(hull);
    world->update();
  }
  VehicleDynamics dynamics;
  ExecutionLayer execution;
  std::unique_ptr<CollisionWorld> world;
  int inflated_hull = -1;
};

SupervisedAgent::SupervisedAgent(std::unique_ptr<Agent> inner, std::unique_ptr<Planner> escape_planner,
                                 std::shared_ptr<const SceneAssets> assets)
    : inner_(std::move(inner)),
      planner_(std::move(escape_planner)),
      assets_(std::move(assets)),
      predictor_(std::make_unique<Predictor>(*assets_)) {}

SupervisedAgent::~SupervisedAgent() = default;

void SupervisedAgent::beginEpisode(const TrackingEnv& env, std::uint64_t seed) {
  inner_->beginEpisode(env, seed);
  seed_ = seed;
  overriding_ = false;
  interventions_ = 0;
  steps_overridden_ = 0;
  plans_ = 0;
  escape_.setPath({});
}

void SupervisedAgent::fillRecord(EpisodeRecord& record) const {
  inner_->fillRecord(record);
  record.interventions = interventions_;
  record.steps_overridden = steps_overridden_;
}

int SupervisedAgent::horizonSteps(const TrackingEnv& env) const {
  return std::max(1,
                  static_cast<int>(std::ceil(env.scene().supervisor.horizon_s / env.scene().episode.dt_s)));
}

int SupervisedAgent::predictedSafeSteps(const TrackingEnv& env, const HybridAction& action,
                                        Continuation then) {
  const SceneConfig& s = env.scene();
  const SupervisorConfig& sup = s.supervisor;
  const VehicleState& x0 = env.vehicle();
  const int steps = horizonSteps(env);
  const double half_length = hullHalfLength(s.auv.shape);
  // Nothing within reach over the horizon: the prediction cannot fail (a conservative shortcut that
  // makes supervision nearly free in open water).
  const double reach = (s.auv.max_speed_mps + 1.0) * sup.horizon_s + half_length + sup.margin_m;
  const Vec3 to_min = x0.p_W - s.workspace.min, to_max = s.workspace.max - x0.p_W;
  const double bounds_distance = std::min(to_min.minCoeff(), to_max.minCoeff());
  if (env.surroundings().clearance() > reach && bounds_distance > reach && s.sensing.range_m > reach)
    return steps;

  Predictor& pr = *predictor_;
  assets_->placeMovingObstacles(*pr.world, env.time());
  pr.dynamics.setState(x0);
  pr.execution = env.execution();
  PathFollower escape = escape_;                    // a copy: predicting must not advance the real follower
  const Vec3 c_W = env.current().velocity(x0.p_W);  // the current, frozen over the horizon
  const auto current = [&](const Vec3&) { return c_W; };
  const double dt = s.episode.dt_s;
  const Vec3 lo = s.workspace.min + Vec3::Constant(sup.margin_m),
             hi = s.workspace.max - Vec3::Constant(sup.margin_m);
  Vec3 previous = x0.p_W;
  for (int k = 0; k < steps; ++k) {
    const VehicleState& x = pr.dynamics.state();
    HybridAction a = action;
    if (k > 0) {
      a = HybridAction{};  // hold
      if (then == Continuation::FollowEscape && !escape.empty())
        a = steerFrom(x, pr.execution.speedSetpoint(), s.auv, dt, escape.lookahead(x.p_W, 4.0), 0.5);
      if (then == Continuation::Flee)
        a = steerFrom(x, pr.execution.speedSetpoint(), s.auv, dt, flee_goal_W_, 0.5);
    }
    const double u_r = (x.R_WB().transpose() * (x.v_W - c_W)).x();
    pr.dynamics.step(pr.execution.apply(a, u_r, pr.dynamics, dt), dt, current, Vec3::Zero());
    const VehicleState& y = pr.dynamics.state();
    if ((y.p_W.array() < lo.array()).any() || (y.p_W.array() > hi.array()).any()) return k;
    if (pr.world->inCollision(pr.inflated_hull, y.X_WB() * assets_->X_BS())) return k;
    if (pr.world->sweptSphereInCollision(previous, y.p_W, hullSweptRadius(s.auv.shape) + sup.margin_m))
      return k;
    previous = y.p_W;
  }
  return steps;
}

HybridAction SupervisedAgent::act(const TrackingEnv& env) {
  const HybridAction proposed = inner_->act(env);
  if (predictedSafe(env, proposed)) {
    overriding_ = false;  // hand control back
    return proposed;
  }
  ++steps_overridden_;
  if (!overriding_) {
    ++interventions_;
    overriding_ = true;
    escape_.setPath({});
  }
  const SceneConfig& s = env.scene();
  const VehicleState& x = env.vehicle();
  const Vec3 p = x.p_W;
  const double dt = s.episode.dt_s;
  // Escape and rejoin: a plan toward the nearest target (or up, when none is left).
  if (planner_ && (escape_.empty() || escape_.finished(p, 2.0) ||
                   escape_.blocked(env.collision(), p, hullSweptRadius(s.auv.shape)))) {
    const int j = env.nearestTarget();
    PlanningRequest request;
    request.start_W = p;
    request.goal_W = j >= 0 ? env.sensedTarget(j) : Vec3(p.x(), p.y(), s.workspace.max.z() - 5.0);
    request.time_budget_s = s.supervisor.plan_time_s;
    request.time_s = env.time();
    request.seed = Rng::derive(seed_, "escape/" + std::to_string(plans_++));
    request.stop_at_first_solution = true;
    const PlanResult result = planner_->plan(request);
    escape_.setPath(result.solved ? result.path_W : std::vector<Vec3>{});
  }
  // Flee: away from the nearest thing sensed.
  const Surroundings& around = env.surroundings();
  Vec3 nearest = p - Vec3(0, 0, 10);
  double best = std::numeric_limits<double>::infinity();
  if (around.seabed.found()) {
    best = around.seabed.distance;
    nearest = around.seabed.p_W_object;
  }
  for (const auto& o : around.obstacles)
    if (o.distance < best) {
      best = o.distance;
      nearest = o.p_W_object;
    }
  const Vec3 away = (p - nearest).norm() > 1e-6 ? Vec3((p - nearest).normalized()) : Vec3::UnitZ();
  flee_goal_W_ = p + 20.0 * away;

  struct Candidate {
    HybridAction action;
    Continuation then;
  };
  std::vector<Candidate> candidates;
  if (!escape_.empty()) {
    PathFollower probe = escape_;
    candidates.push_back(
        {steerFrom(x, env.execution().speedSetpoint(), s.auv, dt, probe.lookahead(p, 4.0), 0.5),
         Continuation::FollowEscape});
  }
  candidates.push_back(
      {steerFrom(x, env.execution().speedSetpoint(), s.auv, dt, flee_goal_W_, 0.5), Continuation::Flee});
  // Slow and drifting with the current, a turn alone does not get away: speed up first.
  HybridAction accelerate;
  accelerate.d = static_cast<int>(Maneuver::Accelerate);
  accelerate.c[0] = 1.0;
  if (!escape_.empty()) candidates.push_back({accelerate, Continuation::FollowEscape});
  candidates.push_back({accelerate, Continuation::Flee});
  HybridAction brake;
  brake.d = static_cast<int>(Maneuver::Brake);
  brake.c[3] = 1.0;
  candidates.push_back({brake, Continuation::Flee});  // shed speed while turning away
  candidates.push_back({brake, Continuation::Hold});
  // The first candidate predicted safe over the whole horizon; otherwise the one safe the longest.
  const int horizon = horizonSteps(env);
  int best_steps = -1;
  HybridAction choice = brake;
  for (const auto& c : candidates) {
    const int safe_steps = predictedSafeSteps(env, c.action, c.then);
    if (safe_steps >= horizon) {
      choice = c.action;
      break;
    }
    if (safe_steps > best_steps) {
      best_steps = safe_steps;
      choice = c.action;
    }
  }
  if (!escape_.empty()) escape_.lookahead(p, 4.0);  // advance the real follower's progress
  return choice;
}

}  // namespace auvlab
