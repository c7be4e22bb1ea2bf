#pragma once
// Target motion models. Targets are kinematic particles that keep clear of obstacles: every move is
// checked with a collision query of a sphere (radius + margin), and a blocked target picks a new
// waypoint or heading instead of entering the obstacle, so every target stays reachable.
//
// Models: random_waypoint (straight legs at constant speed to uniform waypoints in the spawn box),
// constant_velocity (constant speed, random turn rates held for exponential intervals, reflected at the
// spawn box), evasive (random waypoint, but flees directly away from the AUV when it comes close).
//
// Thread safety: a value per environment.

#include <cstdint>
#include <functional>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/scene/scene_types.h"

namespace auvlab {

struct Target {
  Vec3 p_W = Vec3::Zero();
  Vec3 v_W = Vec3::Zero();
  bool captured = false;
  Vec3 waypoint_W = Vec3::Zero();
  double heading = 0.0;
  double turn_rate = 0.0;
  double next_turn_s = 0.0;
};

/// True when a target centred at p_W would be clear of every obstacle.
using FreeCheck = std::function<bool(const Vec3& p_W)>;

class TargetMotion {
 public:
  explicit TargetMotion(const TargetsConfig& config) : c_(config) {}

  /// Spawns targets uniformly in the spawn box, clear of obstacles and at least min_start_distance from
  /// the AUV (relaxed after many failed tries, which a warning reports).
  std::vector<Target> spawn(Rng& rng, const Vec3& p_auv_W, const FreeCheck& free) const;
  /// Moves every uncaptured target by dt seconds.
  void step(std::vector<Target>& targets, double dt, const Vec3& p_auv_W, Rng& rng,
            const FreeCheck& free) const;

 private:
  Vec3 sampleWaypoint(Rng& rng, const FreeCheck& free) const;
  Vec3 clampToSpawn(const Vec3& p) const;
  TargetsConfig c_;
};

}  // namespace auvlab
