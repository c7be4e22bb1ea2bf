#include "auvlab/world/targets.h"

#include <spdlog/spdlog.h>

#include <cmath>

#include "auvlab/common/math.h"

namespace auvlab {

Vec3 TargetMotion::clampToSpawn(const Vec3& p) const {
  return p.cwiseMax(c_.spawn_min).cwiseMin(c_.spawn_max);
}

Vec3 TargetMotion::sampleWaypoint(Rng& rng, const FreeCheck& free) const {
  Vec3 p;
  for (int tries = 0; tries < 200; ++tries) {
    for (int k = 0; k < 3; ++k) p[k] = rng.uniform(c_.spawn_min[k], c_.spawn_max[k]);
    if (free(p)) return p;
  }
  return p;  // a blocked waypoint only makes the target turn again when it gets close
}

std::vector<Target> TargetMotion::spawn(Rng& rng, const Vec3& p_auv_W, const FreeCheck& free) const {
  std::vector<Target> targets(static_cast<std::size_t>(c_.count));
  for (auto& t : targets) {
    double min_distance = c_.min_start_distance_m;
    for (int tries = 0;; ++tries) {
      for (int k = 0; k < 3; ++k) t.p_W[k] = rng.uniform(c_.spawn_min[k], c_.spawn_max[k]);
      if ((t.p_W - p_auv_W).norm() >= min_distance && free(t.p_W)) break;
      if (tries > 0 && tries % 500 == 0) {
        min_distance *= 0.8;
        spdlog::warn("targets: relaxing min_start_distance_m to {:.1f} m to find a free spawn", min_distance);
      }
      if (tries > 5000) break;
    }
    t.waypoint_W = sampleWaypoint(rng, free);
    t.heading = rng.uniform(-kPi, kPi);
    t.turn_rate = 0.0;
    t.next_turn_s = -std::log(1.0 - rng.uniform()) * c_.motion.turn_interval_s;
  }
  return targets;
}

void TargetMotion::step(std::vector<Target>& targets, double dt, const Vec3& p_auv_W, Rng& rng,
                        const FreeCheck& free) const {
  const TargetMotionConfig& m = c_.motion;
  for (auto& t : targets) {
    if (t.captured) {
      t.v_W.setZero();
      continue;
    }
    Vec3 velocity = Vec3::Zero();
    if (m.type == TargetMotionType::ConstantVelocity) {
      t.next_turn_s -= dt;
      if (t.next_turn_s <= 0) {
        t.turn_rate = rng.uniform(-1.0, 1.0) * m.turn_rate_dps * kDegToRad;
        t.next_turn_s = -std::log(1.0 - rng.uniform()) * m.turn_interval_s;
      }
      t.heading = wrapAngle(t.heading + t.turn_rate * dt);
      velocity = m.speed_mps * Vec3(std::cos(t.heading), std::sin(t.heading), 0.0);
    } else {
      const Vec3 away = t.p_W - p_auv_W;
      if (m.type == TargetMotionType::Evasive && away.norm() < m.evade_radius_m && away.norm() > 1e-9) {
        velocity = m.evade_speed_mps * away.normalized();
      } else {
        Vec3 to = t.waypoint_W - t.p_W;
        if (to.norm() < std::max(1.0, m.speed_mps * dt)) {
          t.waypoint_W = sampleWaypoint(rng, free);
          to = t.waypoint_W - t.p_W;
        }
        if (to.norm() > 1e-9) velocity = m.speed_mps * to.normalized();
      }
    }
    Vec3 next = t.p_W + velocity * dt;
    // Reflect at the spawn box (constant velocity and evasive targets), so targets stay in their region.
    for (int k = 0; k < 3; ++k) {
      if (next[k] < c_.spawn_min[k] || next[k] > c_.spawn_max[k]) {
        velocity[k] = -velocity[k];
        if (k < 2 && m.type == TargetMotionType::ConstantVelocity)
          t.heading = std::atan2(velocity.y(), velocity.x());
      }
    }
    next = clampToSpawn(t.p_W + velocity * dt);
    if (free(next)) {
      t.v_W = (next - t.p_W) / dt;
      t.p_W = next;
    } else {
      // Blocked: stay this step and choose another way.
      t.v_W.setZero();
      t.waypoint_W = sampleWaypoint(rng, free);
      t.heading = wrapAngle(t.heading + kPi * rng.uniform(0.5, 1.5));
    }
  }
}

}  // namespace auvlab
