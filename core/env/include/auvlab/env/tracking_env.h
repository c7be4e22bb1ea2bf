#pragma once
// The multi-target tracking MDP (Sec. 3.3, 5.1, 6.1). One TrackingEnv is self-contained: it owns its
// vehicle, collision world clone, current, noise and targets, and shares only the immutable
// SceneAssets, so many environments can run side by side in threads (one thread each).
//
// The three layers of Sec. 4 are visible here: perception (observation.h), decision (an Agent acting on
// the AgentView this class implements, or a Learner on the observation alone; outside), execution
// (execution/execution_layer.h). reset(seed) fixes every random stream of the episode.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/env/agent_view.h"
#include "auvlab/env/episode_record.h"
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

struct StepResult {
  const std::vector<double>* observation = nullptr;
  RewardTerms reward;
  bool done = false;
  Termination termination = Termination::None;
  double clearance_m = 0.0;
  int captured_now = 0;
};

class TrackingEnv final : public AgentView {
 public:
  explicit TrackingEnv(std::shared_ptr<const SceneAssets> assets);

  const std::vector<double>& reset(std::uint64_t seed);
  StepResult step(const HybridAction& action);

  // --- what agents see (AgentView: the decision layer's privileged view) ----------------------------
  const std::vector<double>& observation() const override { return observation_; }
  const SceneConfig& scene() const override { return assets_->scene(); }
  const VehicleState& vehicle() const override { return vehicle_.state(); }
  double speedSetpoint() const override { return execution_.speedSetpoint(); }
  Vec3 currentVelocity(const Vec3& p_W) const override { return current_.velocity(p_W); }
  const CollisionWorld& collision() const override { return *collision_; }
  const Surroundings& surroundings() const override { return surroundings_; }
  double time() const override { return time_s_; }
  int nearestTarget() const override;
  Vec3 sensedTarget(int i) const override { return sensedPoint(targets_[static_cast<std::size_t>(i)].p_W); }
  Vec3 sensedPoint(const Vec3& p_W) const override;

  // --- what tools may look at besides (the runner, the trajectory writer, tests) --------------------
  const ObservationLayout& layout() const { return layout_; }
  const SceneAssets& assets() const { return *assets_; }
  const VehicleDynamics& dynamics() const { return vehicle_; }
  const std::vector<Target>& targets() const { return targets_; }
  /// This step's acoustic noise n(t) of Eq. 4, per source: the observation's s_noise.
  const NoiseSample& noise() const { return acoustic_noise_; }
  /// This step's range error, sensing_gain_m x clip(n(t)): what n(t) does to every sensed range.
  double rangeError() const { return range_error_m_; }
  const OceanCurrent& current() const { return current_; }
  const ExecutionLayer& execution() const { return execution_; }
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
