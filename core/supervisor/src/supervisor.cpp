#include "auvlab/supervisor/supervisor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include <spdlog/spdlog.h>

#include "auvlab/world/ocean_current.h"

namespace auvlab {

namespace {
/// The backups that move (turn away, climb, escape) run at this fraction of the top speed: fast enough
/// to beat the current and moving obstacles (the preconditions), slow enough to turn tightly.
constexpr double kBackupSpeedFraction = 0.75;
/// When no backup keeps the whole margin, the margin given up in steps before none at all: a backup
/// that grazes the margin by centimetres (the model's error of a step) is still the one to run.
constexpr std::array<double, 4> kMarginTiers = {1.0, 0.5, 0.25, 0.0};

/// How fast an obstacle moves, m/s (0 for a static one).
double obstacleSpeed(const ObstacleMotionConfig& m) {
  if (m.type == ObstacleMotionType::Drift) return m.velocity_mps.norm();
  if (m.type == ObstacleMotionType::Waypoints) return m.speed_mps;
  return 0.0;
}

/// The execution layer as the viewed environment holds it now: the scene's vehicle limits and the
/// speed set-point (its only state).
ExecutionLayer executionOf(const AgentView& env) {
  ExecutionLayer execution(env.scene().auv);
  execution.reset(env.speedSetpoint());
  return execution;
}
}  // namespace

struct SupervisedAgent::Predictor {
  Predictor(const SceneAssets& assets)
      // A coarser sub-step than the environment's (at most two per decision step) halves the cost of a
      // prediction; the margin absorbs the difference.
      : dynamics(assets.scene().auv, nullptr,
                 std::max(assets.scene().episode.physics_dt_s, 0.5 * assets.scene().episode.dt_s)),
        execution(assets.scene().auv),
        world(assets.makeCollisionWorld()) {
    const SceneConfig& s = assets.scene();
    for (std::size_t tier = 0; tier < kMarginTiers.size(); ++tier) {
      const double margin = kMarginTiers[tier] * s.supervisor.margin_m;
      Iso3 X_BS;
      CollisionShape hull = hullCollisionShape(s.auv.shape, &X_BS);
      hull.radius += margin;
      if (hull.type == CollisionShape::Type::Box) hull.size += Vec3::Constant(2 * margin);
      inflated_hull[tier] = world->addQuery(hull);
    }
    world->update();
    for (const auto& o : s.obstacles) {
      obstacle_speed = std::max(obstacle_speed, obstacleSpeed(o.motion));
      moving_obstacles = moving_obstacles || o.motion.type != ObstacleMotionType::Static;
    }
    current_bound = currentSpeedBound(s);
  }
  /// One decision step of `a` through the execution layer and the dynamics, in the current `c_W(p_W)`.
  void step(const HybridAction& a, double dt, const std::function<Vec3(const Vec3&)>& c_W) {
    const VehicleState& x = dynamics.state();
    const double u_r = (x.R_WB().transpose() * (x.v_W - c_W(x.p_W))).x();  // speed through the water
    dynamics.step(execution.apply(a, u_r, dynamics, dt), dt, c_W, Vec3::Zero());
  }
  VehicleDynamics dynamics;
  ExecutionLayer execution;
  std::unique_ptr<CollisionWorld> world;
  std::array<int, kMarginTiers.size()> inflated_hull{};  // the hull inflated by each tier's margin
  bool moving_obstacles = false;
  double obstacle_speed = 0.0;  // the fastest moving obstacle, m/s
  double current_bound = 0.0;   // currentSpeedBound() of the scene, m/s
};

const char* SupervisedAgent::backupName(Backup b) {
  switch (b) {
    case Backup::Escape:
      return "escape";
    case Backup::TurnAway:
      return "turn_away";
    case Backup::Climb:
      return "climb";
    case Backup::Station:
      return "station";
    case Backup::Brake:
      return "brake";
    case Backup::Hold:
      return "hold";
  }
  return "?";
}

SupervisedAgent::SupervisedAgent(std::unique_ptr<Agent> inner, std::unique_ptr<Planner> escape_planner,
                                 std::shared_ptr<const SceneAssets> assets)
    : inner_(std::move(inner)),
      planner_(std::move(escape_planner)),
      assets_(std::move(assets)),
      predictor_(std::make_unique<Predictor>(*assets_)) {}

SupervisedAgent::~SupervisedAgent() = default;

void SupervisedAgent::beginEpisode(const AgentView& env, std::uint64_t seed) {
  inner_->beginEpisode(env, seed);
  seed_ = seed;
  overriding_ = false;
  last_overridden_ = false;
  committed_ = {Backup::Brake, Vec3::Zero()};
  interventions_ = 0;
  steps_overridden_ = 0;
  plans_ = 0;
  escape_.setPath({});
  drift_W_ = Vec3::Zero();
  last_step_.reset();
}

void SupervisedAgent::estimateDrift(const AgentView& env) {
  const double dt = env.scene().episode.dt_s;
  if (last_step_ && std::abs(env.time() - (last_step_->time_s + dt)) < 1e-9) {
    Predictor& pr = *predictor_;
    pr.dynamics.setState(last_step_->x);
    pr.execution = last_step_->execution;
    pr.step(last_step_->action, dt,
            [&](const Vec3& p_W) -> Vec3 { return env.currentVelocity(p_W) + drift_W_; });
    // Observer gain 0.5: half of this step's surprise, so one impulsive noise sample fades quickly.
    drift_W_ += 0.5 * (env.vehicle().p_W - pr.dynamics.state().p_W) / dt;
  }
  if (!last_step_)
    last_step_ = std::make_unique<LastStep>(LastStep{env.vehicle(), executionOf(env), {}, 0.0});
  last_step_->x = env.vehicle();
  last_step_->execution = executionOf(env);
  last_step_->time_s = env.time();
}

void SupervisedAgent::fillRecord(EpisodeRecord& record) const {
  inner_->fillRecord(record);
  record.interventions = interventions_;
  record.steps_overridden = steps_overridden_;
}

int SupervisedAgent::horizonSteps(const AgentView& env) const {
  return std::max(1,
                  static_cast<int>(std::ceil(env.scene().supervisor.horizon_s / env.scene().episode.dt_s)));
}

bool SupervisedAgent::provablyClear(const AgentView& env) const {
  // Brake certified in closed form, without predicting: after the action (at most one step of full
  // acceleration) braking stops the vehicle through the water within u^2 / (2 a) plus the autopilot's
  // lag, and the current (its bound plus the observed drift) carries it at most |c| T over the whole
  // prediction. When nothing sensed, no wall and no moving obstacle can come that close, the action is
  // certified (the supervisor's cost in open water).
  const SceneConfig& s = env.scene();
  const Predictor& pr = *predictor_;
  const double dt = s.episode.dt_s, T = (horizonSteps(env) + 1) * dt;
  const double u = env.vehicle().v_W.norm() + pr.current_bound + s.auv.max_accel_mps2 * dt;
  const double stop = u * dt + u * u / (2.0 * s.auv.max_brake_mps2) + u / s.auv.speed_gain_per_s;
  const double reach =
      stop + (pr.current_bound + drift_W_.norm()) * T + hullHalfLength(s.auv.shape) + s.supervisor.margin_m;
  const Vec3 p_W = env.vehicle().p_W;
  const double bounds_distance =
      std::min((p_W - s.workspace.min).minCoeff(), (s.workspace.max - p_W).minCoeff());
  return env.surroundings().clearance() > reach + pr.obstacle_speed * T && bounds_distance > reach &&
         s.sensing.range_m > reach + pr.obstacle_speed * T;
}

std::vector<SupervisedAgent::BackupPlan> SupervisedAgent::freshPlans(const AgentView& env) const {
  const SceneConfig& s = env.scene();
  const VehicleState& x = env.vehicle();
  const Vec3 away = x.p_W - nearestHazard(env);
  const Vec3 p_W_flee = x.p_W + 30.0 * (away.norm() > 1e-6 ? Vec3(away.normalized()) : Vec3::UnitZ());
  Vec3 ahead = x.R_WB().col(0);
  ahead.z() = 0.0;
  ahead = ahead.norm() > 1e-6 ? Vec3(ahead.normalized()) : Vec3::UnitX();
  const double top = s.workspace.max.z() - s.supervisor.margin_m - 2.0 * hullHalfLength(s.auv.shape);
  Vec3 p_W_climb = x.p_W + 20.0 * ahead;
  p_W_climb.z() = std::min(x.p_W.z() + 20.0, top);
  std::vector<BackupPlan> plans;
  if (!escape_.empty()) plans.push_back({Backup::Escape, Vec3::Zero()});
  plans.push_back({Backup::TurnAway, p_W_flee});
  plans.push_back({Backup::Climb, p_W_climb});
  plans.push_back({Backup::Station, Vec3::Zero(), env.currentVelocity(x.p_W) + drift_W_});
  plans.push_back({Backup::Brake, Vec3::Zero()});
  plans.push_back({Backup::Hold, Vec3::Zero()});
  return plans;
}

namespace {
/// Steer along the world direction `d_W` at `speed_mps`: accelerate first when the vehicle already
/// points within 60 degrees of it (moving then gets away), otherwise turn first (yaw, then pitch toward
/// the direction's elevation clamped inside the pitch limit, so a direction straight down is reachable).
/// A turn wider than 90 degrees keeps the sense it started with (`turn_sense`, +1 left, -1 right, 0 not
/// turning wide): the direction behind the vehicle is reached either way, and a sense picked afresh
/// each step would flip on a small disturbance, so the policy certified at one step would not be the
/// one run at the next.
HybridAction headAlong(const VehicleState& x, double speed_setpoint, const AuvConfig& auv, double dt,
                       const Vec3& d_W, double speed_mps, int& turn_sense) {
  HybridAction a;
  const Vec3 f_W = x.R_WB().col(0);  // the nose
  const Vec3 d = d_W.normalized();
  const double horizontal = std::hypot(d.x(), d.y());
  double yaw_error =
      horizontal > 0.3 ? wrapAngle(std::atan2(d.y(), d.x()) - std::atan2(f_W.y(), f_W.x())) : 0.0;
  if (std::abs(yaw_error) <= 0.5 * kPi) {
    turn_sense = 0;
  } else {
    if (turn_sense == 0) turn_sense = yaw_error > 0 ? 1 : -1;
    if (yaw_error * turn_sense < 0) yaw_error += turn_sense * 2.0 * kPi;  // the long way round
  }
  const double max_pitch = 0.9 * auv.max_pitch_deg * kDegToRad;
  const double pitch_error = std::clamp(std::asin(std::clamp(d.z(), -1.0, 1.0)), -max_pitch, max_pitch) -
                             std::asin(std::clamp(f_W.z(), -1.0, 1.0));
  const bool speed_up = speed_setpoint < speed_mps - 1e-6;
  const bool must_yaw = std::abs(yaw_error) > 10.0 * kDegToRad,
             must_pitch = std::abs(pitch_error) > 5.0 * kDegToRad;
  if ((speed_up && f_W.dot(d) > 0.5) || (!must_yaw && !must_pitch)) {
    a.d = static_cast<int>(Maneuver::Accelerate);
    a.c[0] = std::clamp((speed_mps - speed_setpoint) / (auv.max_accel_mps2 * dt), -1.0, 1.0);
  } else if (must_yaw) {
    a.d = static_cast<int>(Maneuver::Yaw);
    a.c[1] = std::clamp(yaw_error / (2.0 * dt) / (auv.max_yaw_rate_dps * kDegToRad), -1.0, 1.0);
  } else {
    a.d = static_cast<int>(Maneuver::Pitch);
    a.c[2] = std::clamp(pitch_error / (2.0 * dt) / (auv.max_pitch_rate_dps * kDegToRad), -1.0, 1.0);
  }
  return a;
}
}  // namespace

HybridAction SupervisedAgent::backupAction(BackupPlan& plan, const VehicleState& x, double speed_setpoint,
                                           const AuvConfig& auv, double dt, PathFollower& escape) const {
  const double speed = kBackupSpeedFraction * auv.max_speed_mps;
  HybridAction full_brake;
  full_brake.d = static_cast<int>(Maneuver::Brake);
  full_brake.c[3] = 1.0;
  switch (plan.kind) {
    case Backup::Hold:
      return {};
    case Backup::Brake:
      return full_brake;
    case Backup::Station:
      // Head into the drift at its speed; under 5 cm/s there is nothing to stem: brake.
      if (plan.v_W_stem.norm() < 0.05) return full_brake;
      return headAlong(x, speed_setpoint, auv, dt, -plan.v_W_stem, std::min(plan.v_W_stem.norm(), speed),
                       plan.turn_sense);
    case Backup::TurnAway:
    case Backup::Climb:
      return headAlong(x, speed_setpoint, auv, dt, plan.p_W_aim - x.p_W, speed, plan.turn_sense);
    case Backup::Escape:
      if (escape.empty()) return {};
      return headAlong(x, speed_setpoint, auv, dt, escape.lookahead(x.p_W, 4.0) - x.p_W, speed,
                       plan.turn_sense);
  }
  return {};
}

int SupervisedAgent::predictedSafeSteps(const AgentView& env, const HybridAction& first, Backup backup) {
  for (BackupPlan& plan : freshPlans(env))
    if (plan.kind == backup) return predictedSafeSteps(env, first, plan);
  return 0;  // an escape without a plan
}

int SupervisedAgent::predictedSafeSteps(const AgentView& env, const HybridAction& first, BackupPlan& backup,
                                        std::size_t tier) {
  ++predictions_;
  const SceneConfig& s = env.scene();
  const SupervisorConfig& sup = s.supervisor;
  const int steps = 1 + horizonSteps(env);
  Predictor& pr = *predictor_;
  pr.dynamics.setState(env.vehicle());
  pr.execution = executionOf(env);
  PathFollower escape = escape_;  // a copy: predicting must not advance the real follower
  // The current of this moment at each predicted position (its change over a few seconds is small),
  // plus the observed drift.
  const auto current = [&](const Vec3& p_W) -> Vec3 { return env.currentVelocity(p_W) + drift_W_; };
  const double dt = s.episode.dt_s;
  // The workspace less the margin; where the vehicle already is inside the margin (a disturbance took
  // it there), no farther out than it is, so that the backups that lead back in are certified.
  const double margin = kMarginTiers[tier] * sup.margin_m;
  const Vec3 p0_W = env.vehicle().p_W;
  const Vec3 lo = (s.workspace.min + Vec3::Constant(margin)).cwiseMin(p0_W),
             hi = (s.workspace.max - Vec3::Constant(margin)).cwiseMax(p0_W);
  Vec3 previous = p0_W;
  BackupPlan run = backup;  // its turning sense evolves along the prediction
  for (int k = 0; k < steps; ++k) {
    const VehicleState& x = pr.dynamics.state();
    pr.step(k == 0 ? first : backupAction(run, x, pr.execution.speedSetpoint(), s.auv, dt, escape), dt,
            current);
    if (k == 1) backup.turn_sense = run.turn_sense;  // as the backup starts from the next step's state
    const VehicleState& y = pr.dynamics.state();
    if ((y.p_W.array() < lo.array()).any() || (y.p_W.array() > hi.array()).any()) return k;
    if (pr.moving_obstacles) assets_->placeMovingObstacles(*pr.world, env.time() + (k + 1) * dt);
    if (pr.world->inCollision(pr.inflated_hull[tier], y.X_WB() * assets_->X_BS())) return k;
    if (pr.world->sweptSphereInCollision(previous, y.p_W, hullSweptRadius(s.auv.shape) + margin)) return k;
    previous = y.p_W;
  }
  return steps;
}

bool SupervisedAgent::certified(const AgentView& env, const HybridAction& action) {
  const int all = 1 + horizonSteps(env);
  // The backup that certified the last step, with its aim as it was then: the one recursive
  // feasibility says still works, and the likeliest to certify this step too.
  BackupPlan committed = committed_;
  if (predictedSafeSteps(env, action, committed) >= all) {
    committed_ = committed;  // with the turning sense the prediction fixed
    return true;
  }
  for (BackupPlan& plan : freshPlans(env))
    if (!(plan == committed_) && predictedSafeSteps(env, action, plan) >= all) {
      committed_ = plan;
      return true;
    }
  return false;
}

void SupervisedAgent::planEscape(const AgentView& env) {
  const SceneConfig& s = env.scene();
  const Vec3 p_W = env.vehicle().p_W;
  if (!planner_ || !(escape_.empty() || escape_.finished(p_W, 2.0) ||
                     escape_.blocked(env.collision(), p_W, hullSweptRadius(s.auv.shape))))
    return;
  // Escape and rejoin: a plan toward the nearest target (or up, when none is left).
  const int j = env.nearestTarget();
  PlanningRequest request;
  request.start_W = p_W;
  request.goal_W = j >= 0 ? env.sensedTarget(j) : Vec3(p_W.x(), p_W.y(), s.workspace.max.z() - 5.0);
  request.time_budget_s = s.supervisor.plan_time_s;
  request.time_s = env.time();
  request.seed = Rng::derive(seed_, "escape/" + std::to_string(plans_++));
  request.stop_at_first_solution = true;
  const PlanResult result = planner_->plan(request);
  escape_.setPath(result.solved ? result.path_W : std::vector<Vec3>{});
}

HybridAction SupervisedAgent::act(const AgentView& env) {
  estimateDrift(env);
  const HybridAction chosen = choose(env);
  last_step_->action = chosen;
  return chosen;
}

HybridAction SupervisedAgent::choose(const AgentView& env) {
  const HybridAction proposed = inner_->act(env);
  last_overridden_ = false;
  if (provablyClear(env) || certified(env, proposed)) {
    overriding_ = false;  // (hand control back)
    return proposed;
  }
  last_overridden_ = true;
  ++steps_overridden_;
  if (!overriding_) {
    ++interventions_;
    overriding_ = true;
    escape_.setPath({});
  }
  planEscape(env);
  committed_ = backupToRun(env);
  const VehicleState& x = env.vehicle();
  if (!escape_.empty()) escape_.lookahead(x.p_W, 4.0);  // advance the real follower, whatever the backup
  return backupAction(committed_, x, env.speedSetpoint(), env.scene().auv, env.scene().episode.dt_s, escape_);
}

SupervisedAgent::BackupPlan SupervisedAgent::backupToRun(const AgentView& env) {
  // The backups from the present state: the committed one first (so the vehicle does not dither),
  // then the fresh ones. Tier by tier of margin given up, the first certified over the horizon; with
  // none left to give up, the one predicted safe the longest; when every one fails at once, turn away.
  const SceneConfig& s = env.scene();
  const VehicleState& x = env.vehicle();
  const int all = 1 + horizonSteps(env);
  std::vector<BackupPlan> plans = freshPlans(env);
  BackupPlan chosen = plans[escape_.empty() ? 0 : 1];  // the fresh turn-away
  if (committed_.kind != Backup::Escape || !escape_.empty()) {
    plans.erase(std::remove(plans.begin(), plans.end(), committed_), plans.end());  // predicted once
    plans.insert(plans.begin(), committed_);
  }
  for (std::size_t tier = 0; tier < kMarginTiers.size(); ++tier) {
    int longest = 0;
    for (BackupPlan plan : plans) {
      PathFollower probe = escape_;  // a copy: predicting must not advance the real follower
      const HybridAction first = backupAction(plan, x, env.speedSetpoint(), s.auv, s.episode.dt_s, probe);
      const int safe_steps = predictedSafeSteps(env, first, plan, tier);
      if (safe_steps >= all) return plan;
      if (tier + 1 == kMarginTiers.size() && safe_steps > longest) {
        longest = safe_steps;
        chosen = plan;
      }
    }
  }
  return chosen;
}

// ---------------------------------------------------------------------------------------------------
double currentSpeedBound(const SceneConfig& scene) {
  if (!scene.current.enabled) return 0.0;
  const OceanCurrent field(scene.current, scene.workspace);
  // v(r) = sum_l phi_l(r) theta_l with independent Gaussian weights (mean m, deviation sigma per
  // component): each component of v is Gaussian with mean phi_sum(r) m and deviation sigma |phi(r)|_2.
  // The bound: the mean's speed plus four deviations on each component, at the worst sampled point.
  const auto bound_at = [&](const Vec3& r_W) {
    double sum = 0.0, sum_sq = 0.0;
    for (int l = 0; l < field.basisCount(); ++l) {
      const double phi = field.basis(l, r_W);
      sum += phi;
      sum_sq += phi * phi;
    }
    return sum * scene.current.mean_flow_mps.norm() +
           4.0 * scene.current.ou.sigma_mps * std::sqrt(3.0 * sum_sq);
  };
  double peak = 0.0;
  constexpr int kSamples = 12;
  const Vec3 extent = scene.workspace.max - scene.workspace.min;
  for (int i = 0; i <= kSamples; ++i)
    for (int j = 0; j <= kSamples; ++j)
      for (int k = 0; k <= kSamples; ++k)
        peak = std::max(peak, bound_at(scene.workspace.min + extent.cwiseProduct(Vec3(i, j, k) / kSamples)));
  for (const Vec3& c_W : field.centres()) peak = std::max(peak, bound_at(c_W));  // it peaks near them
  return peak;
}

std::vector<SupervisorPreconditionWarning> checkSupervisorPreconditions(
    const SceneConfig& scene, const std::function<SourceLocation(const std::string&)>& locate) {
  std::vector<SupervisorPreconditionWarning> out;
  const AuvConfig& auv = scene.auv;
  const SupervisorConfig& sup = scene.supervisor;
  char buf[320];
  const double stop_s = auv.max_speed_mps / auv.max_brake_mps2 + 2.0 * auv.attitude_time_constant_s;
  if (sup.horizon_s < stop_s) {
    std::snprintf(buf, sizeof buf,
                  "supervisor.horizon_s %.2f s is shorter than stopping from top speed (%.2f s): a backup "
                  "cannot be certified in time",
                  sup.horizon_s, stop_s);
    out.push_back({locate("supervisor.horizon_s"), buf});
  }
  // The moving backups must beat the strongest current, and moving obstacles with it.
  const double backup_speed = kBackupSpeedFraction * auv.max_speed_mps, current = currentSpeedBound(scene);
  if (current >= backup_speed) {
    std::snprintf(buf, sizeof buf,
                  "the current can reach %.2f m/s, not slower than the speed of the backups, %.2f m/s: the "
                  "vehicle may not get away from what the current pushes it onto",
                  current, backup_speed);
    out.push_back({locate("current.mean_flow_mps"), buf});
  }
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const double speed = obstacleSpeed(scene.obstacles[i].motion);
    if (speed > 0.0 && speed + current >= backup_speed) {
      std::snprintf(buf, sizeof buf,
                    "obstacle '%s' moves at %.2f m/s: with the current (up to %.2f m/s) not slower than "
                    "the backups' speed %.2f m/s, it can run the vehicle down",
                    scene.obstacles[i].name.c_str(), speed, current, backup_speed);
      out.push_back({locate("obstacles[" + std::to_string(i) + "].motion"), buf});
    }
  }
  return out;
}

}  // namespace auvlab
