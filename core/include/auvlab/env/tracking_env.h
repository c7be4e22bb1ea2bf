#pragma once
// The multi-target tracking MDP (Sec. 3.3, 5.1, 6.1). One TrackingEnv is self-contained: it owns its
// vehicle, collision world clone, current, noise and targets, and shares only the immutable
// SceneAssets, so many environments can run side by side in threads (one thread each).
//
// The three layers of Sec. 4 are visible here: perception (observation.h), decision (an Agent, outside),
// execution (execution/execution_layer.h). reset(seed) fixes every random stream of the episode.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/env/observation.h"
#include "auvlab/execution/execution_layer.h"
#include "auvlab/world/noise.h"
#include "auvlab/world/ocean_current.h"
#include "auvlab/world/scene_assets.h"
#include "auvlab/world/targets.h"

namespace auvlab {

/// The reward of Eq. 36 with each term (Eq. 37-40).
struct RewardTerms {
  double distance = 0.0;   // r_d = alpha_d (d(t-1) - d(t)) to the nearest uncaptured target
  double goal = 0.0;       // r_g = alpha_g per target captured this step
  double collision = 0.0;  // r_c = -alpha_c on collision
  double boundary = 0.0;   // r_b = -alpha_b on leaving the workspace
  double total() const { return distance + goal + collision + boundary; }
};

enum class Termination { None, Success, Collision, OutOfBounds, StepLimit };
const char* terminationName(Termination t);

struct EpisodeRecord {
  int episode = 0;
  double ret = 0.0;
  int steps = 0;
  bool success = false;
  bool collision = false;
  bool out_of_bounds = false;
  int targets_captured = 0;
  double path_length_m = 0.0;
  double min_clearance_m = 0.0;  // capped at the sensing range (nothing nearer was sensed)
  int interventions = 0;         // supervisor take-overs (issue 3); 0 without a supervisor
  int steps_overridden = 0;
  Termination termination = Termination::None;
};

struct StepResult {
  const std::vector<double>* observation = nullptr;
  RewardTerms reward;
  bool done = false;
  Termination termination = Termination::None;
  double clearance_m = 0.0;
  int captured_now = 0;
};

class TrackingEnv {
 public:
  explicit TrackingEnv(std::shared_ptr<const SceneAssets> assets);

  const std::vector<double>& reset(std::uint64_t seed);
  StepResult step(const HybridAction& action);

  // --- what agents and tools may look at (the decision layer's privileged view) ---------------------
  const ObservationLayout& layout() const { return layout_; }
  const std::vector<double>& observation() const { return observation_; }
  const SceneConfig& scene() const { return assets_->scene(); }
  const SceneAssets& assets() const { return *assets_; }
  const VehicleState& vehicle() const { return vehicle_.state(); }
  const VehicleDynamics& dynamics() const { return vehicle_; }
  const std::vector<Target>& targets() const { return targets_; }
  /// Index of the nearest uncaptured target (true positions), -1 when all are captured.
  int nearestTarget() const;
  /// The sensed position of target i: its true position moved along the line of sight by this step's
  /// range error.
  Vec3 sensedTarget(int i) const { return sensedPoint(targets_[static_cast<std::size_t>(i)].p_W); }
  /// A world point as the vehicle's sonar senses it this step: the range from the AUV to p_W plus the
  /// range error (floored at zero), along the same line of sight.
  Vec3 sensedPoint(const Vec3& p_W) const;
  /// This step's acoustic noise n(t) of Eq. 4, per source: the observation's s_noise.
  const NoiseSample& noise() const { return acoustic_noise_; }
  /// This step's range error, sensing_gain_m x clip(n(t)): what n(t) does to every sensed range.
  double rangeError() const { return range_error_m_; }
  const OceanCurrent& current() const { return current_; }
  const CollisionWorld& collision() const { return *collision_; }
  const Surroundings& surroundings() const { return surroundings_; }
  const ExecutionLayer& execution() const { return execution_; }
  double time() const { return time_s_; }
  int stepCount() const { return steps_; }
  bool done() const { return done_; }
  const EpisodeRecord& record() const { return record_; }
  /// Pose of the hull's collision shape for a body pose.
  Iso3 hullPose(const Iso3& X_WB) const { return X_WB * assets_->X_BS(); }
  /// True when a hull at X_WB would touch anything (no side effects; the supervisor uses it).
  bool hullInCollision(const Iso3& X_WB) const;
  bool insideWorkspace(const Vec3& p_W) const;

 private:
  void updateObstacles();
  void perceive();
  bool targetFree(const Vec3& p_W) const;

  std::shared_ptr<const SceneAssets> assets_;
  std::unique_ptr<CollisionWorld> collision_;
  ObservationLayout layout_;
  FeatureScales scales_;
  VehicleDynamics vehicle_;
  ExecutionLayer execution_;
  OceanCurrent current_;
  TargetMotion target_motion_;
  std::vector<Target> targets_;
  NoiseChannel acoustic_channel_;  // n(t): observed, and the error of every sensed range
  std::array<NoiseChannel, 3> actuation_noise_;
  NoiseSample acoustic_noise_;
  double range_error_m_ = 0.0;
  Surroundings surroundings_;
  Rng rng_;
  std::vector<double> observation_;
  EpisodeRecord record_;
  double time_s_ = 0.0;
  int steps_ = 0;
  bool done_ = true;
};

}  // namespace auvlab
