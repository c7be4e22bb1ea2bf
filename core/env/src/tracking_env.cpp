#include "auvlab/env/tracking_env.h"

#include <cmath>
#include <limits>
#include <numeric>

namespace auvlab {

const char* terminationName(Termination t) {
  switch (t) {
    case Termination::None:
      return "running";
    case Termination::Success:
      return "success";
    case Termination::Collision:
      return "collision";
    case Termination::OutOfBounds:
      return "out_of_bounds";
    case Termination::StepLimit:
      return "step_limit";
  }
  return "?";
}

namespace {
std::array<NoiseChannel, 3> channels(const NoiseConfig& c) {
  return {NoiseChannel(c), NoiseChannel(c), NoiseChannel(c)};
}

double geologicalStd(const GeologicalNoiseConfig& c) {
  GeologicalNoise g(c);
  double s = 0.0;
  for (double h : g.taps()) s += h * h;
  return std::max(1e-9, c.sigma * std::sqrt(s));
}
}  // namespace

TrackingEnv::TrackingEnv(std::shared_ptr<const SceneAssets> assets)
    : assets_(std::move(assets)),
      collision_(assets_->makeCollisionWorld()),
      layout_(presetLayout(assets_->scene().observation.preset)),
      vehicle_(assets_->scene().auv, assets_->bulletTerrain(), assets_->scene().episode.physics_dt_s),
      execution_(assets_->scene().auv),
      current_(assets_->scene().current, assets_->scene().workspace),
      target_motion_(assets_->scene().targets),
      acoustic_channel_(assets_->scene().noise),
      actuation_noise_(channels(assets_->scene().noise)) {
  const SceneConfig& s = assets_->scene();
  scales_.workspace_min = s.workspace.min;
  scales_.workspace_max = s.workspace.max;
  scales_.target_range_m = s.sensing.target_range_m;
  scales_.sensing_range_m = s.sensing.range_m;
  scales_.speed_mps = 1.5 * s.auv.max_speed_mps;
  scales_.current_mps = 1.0;
  // Each n_* feature is 0.5 + 0.5 tanh(n / (2 s)), s the source's nominal scale: twice the scale keeps
  // tanh nearly linear where the source spends its time (faster vehicles, stronger current and the
  // alpha-stable tails go beyond s), so the features stay a linear read-out of the range error.
  constexpr double kNoiseFeatureSpan = 2.0;
  scales_.noise = {std::max(1e-9, s.noise.vehicle.sigma0), s.noise.biological.gamma,
                   geologicalStd(s.noise.geological),
                   std::max(1e-9, s.noise.turbulence.sigma0 /
                                      std::sqrt(1 - s.noise.turbulence.rho * s.noise.turbulence.rho))};
  for (double& scale : scales_.noise) scale *= kNoiseFeatureSpan;
  observation_.assign(static_cast<std::size_t>(layout_.dim()), 0.0);
}

bool TrackingEnv::insideWorkspace(const Vec3& p) const {
  const auto& ws = scene().workspace;
  return (p.array() >= ws.min.array()).all() && (p.array() <= ws.max.array()).all();
}

bool TrackingEnv::hullInCollision(const Iso3& X_WB) const {
  return collision_->inCollision(SceneAssets::kHullQuery, hullPose(X_WB));
}

bool TrackingEnv::targetFree(const Vec3& p_W) const {
  return !collision_->inCollision(SceneAssets::kTargetQuery, Iso3(Eigen::Translation3d(p_W))) &&
         !collision_->underSeabed(p_W, scene().workspace.max.z());
}

int TrackingEnv::nearestTarget() const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (targets_[i].captured) continue;
    const double d = (targets_[i].p_W - vehicle_.state().p_W).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void TrackingEnv::updateObstacles() {
  assets_->placeMovingObstacles(*collision_, time_s_);
}

const std::vector<double>& TrackingEnv::reset(std::uint64_t seed) {
  const SceneConfig& s = scene();
  rng_.reseed(Rng::derive(seed, "env"));
  current_.reset(seed);
  acoustic_channel_.reset(seed, "noise/acoustic");
  for (int k = 0; k < 3; ++k)
    actuation_noise_[static_cast<std::size_t>(k)].reset(seed, "noise/actuation/" + std::to_string(k));
  time_s_ = 0.0;
  steps_ = 0;
  done_ = false;
  updateObstacles();

  // Start pose: fixed, or sampled clear of obstacles (2 m of clearance).
  Vec3 p0 = s.auv.start.position;
  double yaw0 = s.auv.start.yaw_deg * kDegToRad;
  const double pitch0 = s.auv.start.pitch_deg * kDegToRad;
  if (s.auv.start.sample) {
    for (int tries = 0; tries < 1000; ++tries) {
      for (int k = 0; k < 3; ++k) p0[k] = rng_.uniform(s.auv.start.region_min[k], s.auv.start.region_max[k]);
      yaw0 = rng_.uniform(-kPi, kPi);
      const Iso3 X = makePose(p0, rotationFromYawPitch(yaw0, pitch0));
      if (!hullInCollision(X) && !collision_->underSeabed(p0, s.workspace.max.z()) &&
          collision_->surroundings(SceneAssets::kHullQuery, hullPose(X), 2.0, 1).clearance() > 2.0)
        break;
    }
  }
  vehicle_.reset(p0, yaw0, pitch0);
  if (s.auv.start.speed_mps > 0) {
    VehicleState x = vehicle_.state();
    x.v_W = x.R_WB() * Vec3(s.auv.start.speed_mps, 0, 0);
    vehicle_.setState(x);
  }
  execution_.reset(std::min(s.auv.start.speed_mps, s.auv.max_speed_mps));
  targets_ = target_motion_.spawn(rng_, p0, [this](const Vec3& p) { return targetFree(p); });

  record_ = EpisodeRecord{};
  record_.min_clearance_m = s.sensing.range_m;
  perceive();
  record_.min_clearance_m = std::min(record_.min_clearance_m, surroundings_.clearance());
  return observation_;
}

Vec3 TrackingEnv::sensedPoint(const Vec3& p_W) const {
  const Vec3 d_W = p_W - vehicle_.state().p_W;
  const double range = d_W.norm();
  if (range < 1e-9) return p_W;
  return vehicle_.state().p_W + (std::max(0.0, range + range_error_m_) / range) * d_W;
}

void TrackingEnv::perceive() {
  const SceneConfig& s = scene();
  const VehicleState& x = vehicle_.state();
  const Mat3 R_WB = x.R_WB();
  const Mat3 R_BW = R_WB.transpose();

  surroundings_ = collision_->surroundings(SceneAssets::kHullQuery, hullPose(x.X_WB()), s.sensing.range_m, 2);
  const Vec3 c_W = current_.velocity(x.p_W);
  // One acoustic noise n(t) per step (Eq. 4): the sonar's every range carries it, and the vehicle
  // observes its four sources (s_noise), so the noise features say how far to trust this step's ranges.
  acoustic_noise_ = acoustic_channel_.sample(x.v_W.norm(), c_W.norm());
  range_error_m_ = s.noise.sensing_gain_m * std::clamp(acoustic_noise_.sum(), -s.noise.clip, s.noise.clip);

  PerceptionInput in;
  in.p_W = x.p_W;
  in.v_B = R_BW * x.v_W;
  in.speed = x.v_W.norm();
  in.yaw = x.yaw;
  in.pitch = x.pitch;
  in.time_ratio = static_cast<double>(steps_) / s.episode.max_steps;
  // The two nearest uncaptured targets, as sensed.
  std::vector<std::pair<double, int>> order;
  int captured = 0;
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (targets_[i].captured) {
      ++captured;
      continue;
    }
    order.emplace_back((targets_[i].p_W - x.p_W).norm(), static_cast<int>(i));
  }
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < 2 && k < order.size(); ++k) {
    in.target_B[k] = R_BW * (sensedTarget(order[k].second) - x.p_W);
    in.target_valid[k] = true;
  }
  in.captured_fraction = static_cast<double>(captured) / static_cast<double>(targets_.size());
  in.current_B = R_BW * c_W;
  for (std::size_t k = 0; k < 2 && k < surroundings_.obstacles.size(); ++k) {
    const Proximity& p = surroundings_.obstacles[k];
    in.obstacle_B[k] = R_BW * (sensedPoint(p.p_W_object) - x.p_W);
    in.obstacle_distance[k] = std::max(0.0, p.distance + range_error_m_);
    in.obstacle_valid[k] = true;
  }
  if (surroundings_.seabed.found()) {
    in.seabed_valid = true;
    in.seabed_distance = std::max(0.0, surroundings_.seabed.distance + range_error_m_);
  }
  in.noise = {acoustic_noise_.veh, acoustic_noise_.bio, acoustic_noise_.geo, acoustic_noise_.turb};
  buildObservation(layout_, scales_, in, observation_.data());
}

StepResult TrackingEnv::step(const HybridAction& action) {
  if (done_) throw std::logic_error("TrackingEnv::step called on a finished episode; call reset()");
  const SceneConfig& s = scene();
  const double dt = s.episode.dt_s;

  // Distance reward follows the nearest uncaptured target at the start of the step.
  const int j = nearestTarget();
  const double d_before =
      j >= 0 ? (targets_[static_cast<std::size_t>(j)].p_W - vehicle_.state().p_W).norm() : 0.0;
  const Vec3 p_before = vehicle_.state().p_W;

  // Execution layer -> actuation, with the disturbance f_d from the actuation noise channels.
  const VehicleState& x0 = vehicle_.state();
  const Vec3 c0_W = current_.velocity(x0.p_W);
  const double u_r = (x0.R_WB().transpose() * (x0.v_W - c0_W)).x();
  const ActuatorCommand command = execution_.apply(action, u_r, vehicle_, dt);
  Vec3 f_d_W = Vec3::Zero();
  const double c_speed = c0_W.norm();
  for (int k = 0; k < 3; ++k)
    f_d_W[k] = s.noise.actuation_gain_n *
               std::clamp(actuation_noise_[static_cast<std::size_t>(k)].sample(x0.v_W.norm(), c_speed).sum(),
                          -s.noise.clip, s.noise.clip);
  vehicle_.step(
      command, dt, [this](const Vec3& p) { return current_.velocity(p); }, f_d_W);

  time_s_ += dt;
  ++steps_;
  current_.step(dt);
  updateObstacles();
  const Vec3 p_auv = vehicle_.state().p_W;
  target_motion_.step(targets_, dt, p_auv, rng_, [this](const Vec3& p) { return targetFree(p); });

  StepResult result;
  // FCL decides collision: the hull where the step ends, and the swept centre line of the step (a hull
  // moving 1 m per step could otherwise pass through a thin obstacle or dip under the seabed unseen).
  const double hull_radius = hullSweptRadius(s.auv.shape);
  const bool collided = hullInCollision(vehicle_.state().X_WB()) ||
                        collision_->sweptSphereInCollision(p_before, p_auv, hull_radius);
  const bool outside = !insideWorkspace(p_auv);
  for (auto& t : targets_) {
    if (!t.captured && (t.p_W - p_auv).norm() < s.auv.capture_radius_m) {
      t.captured = true;
      ++result.captured_now;
    }
  }
  const double d_after = j >= 0 ? (targets_[static_cast<std::size_t>(j)].p_W - p_auv).norm() : 0.0;
  result.reward.distance = j >= 0 ? s.reward.alpha_d * (d_before - d_after) : 0.0;
  result.reward.goal = s.reward.alpha_g * result.captured_now;
  result.reward.collision = collided ? -s.reward.alpha_c : 0.0;
  result.reward.boundary = outside ? -s.reward.alpha_b : 0.0;

  perceive();
  result.clearance_m = collided ? 0.0 : std::min(surroundings_.clearance(), s.sensing.range_m);

  record_.targets_captured += result.captured_now;
  const bool all_captured = record_.targets_captured == static_cast<int>(targets_.size());
  if (collided) {
    result.termination = Termination::Collision;
  } else if (outside) {
    result.termination = Termination::OutOfBounds;
  } else if (all_captured) {
    result.termination = Termination::Success;
  } else if (steps_ >= s.episode.max_steps) {
    result.termination = Termination::StepLimit;
  }
  result.done = result.termination != Termination::None;
  done_ = result.done;

  record_.ret += result.reward.total();
  record_.steps = steps_;
  record_.path_length_m += (p_auv - p_before).norm();
  record_.min_clearance_m = std::min(record_.min_clearance_m, result.clearance_m);
  record_.collision = collided;
  record_.out_of_bounds = outside;
  record_.success = result.termination == Termination::Success;
  record_.termination = result.termination;
  result.observation = &observation_;
  return result;
}

}  // namespace auvlab
