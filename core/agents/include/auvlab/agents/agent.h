#pragma once
// The decision layer as the runner sees it. Planners-as-trackers, built-in controllers and agent plugins
// are Agents: each step the runner hands the agent a view of the environment (env/agent_view.h: its
// observation and the privileged state classical controllers read) and executes the hybrid action it
// returns. A learner (plugin_api/learner.h) acts on the observation alone; the runner evaluates it as an
// Agent through plugin_api/learner_agent.h.
//
// Thread safety: an Agent serves one environment and one thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/env/agent_view.h"
#include "auvlab/env/episode_record.h"
#include "auvlab/execution/hybrid_action.h"

namespace auvlab {

class Agent {
 public:
  virtual ~Agent() = default;
  virtual std::string name() const = 0;
  virtual void beginEpisode(const AgentView& /*env*/, std::uint64_t /*seed*/) {}
  virtual HybridAction act(const AgentView& env) = 0;
  /// Adds what the agent knows to the episode record (the supervisor's interventions).
  virtual void fillRecord(EpisodeRecord& /*record*/) const {}
  virtual void endEpisode(const EpisodeRecord& /*record*/) {}
};

/// The hybrid action that turns the vehicle toward p_goal_W (yaw first, then pitch, each rate sized to
/// remove the error in about two steps) and otherwise moves the speed set-point toward
/// speed_fraction x max_speed. Shared by the greedy agent and the path followers.
HybridAction steerToward(const AgentView& env, const Vec3& p_goal_W, double speed_fraction = 1.0);
/// The same from an explicit state (the supervisor's predictor steers simulated vehicles).
HybridAction steerFrom(const VehicleState& x, double speed_setpoint, const AuvConfig& auv, double dt,
                       const Vec3& p_goal_W, double speed_fraction = 1.0);

/// The nearest point of anything the vehicle must not touch: a sensed obstacle, the seabed, or a wall of
/// the workspace (leaving it ends the episode). `distance` receives the distance to it from p_W.
Vec3 nearestHazard(const AgentView& env, double* distance = nullptr);

/// Pure pursuit of the nearest uncaptured target (sensed position): turn toward it, yaw first, then
/// pitch, and run at full speed when it lies ahead. It knows nothing of obstacles.
class GreedyAgent final : public Agent {
 public:
  std::string name() const override { return "greedy"; }
  HybridAction act(const AgentView& env) override;
};

/// Uniform random hybrid actions from its own seeded stream.
class RandomAgent final : public Agent {
 public:
  std::string name() const override { return "random"; }
  void beginEpisode(const AgentView& env, std::uint64_t seed) override;
  HybridAction act(const AgentView& env) override;

 private:
  Rng rng_;
};

/// A test agent for the supervisor: it steers at full speed at the nearest hazard (obstacle, seabed or
/// workspace wall), the worst a policy can do on purpose. Not a tracking agent.
class AdversaryAgent final : public Agent {
 public:
  std::string name() const override { return "adversary"; }
  HybridAction act(const AgentView& env) override;
};

}  // namespace auvlab
