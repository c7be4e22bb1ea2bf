#pragma once
// The decision layer as the runner sees it. Learners, planners-as-trackers and built-in controllers are
// all Agents: each step the runner hands the agent the environment (its observation and, for classical
// controllers, the privileged state) and executes the hybrid action it returns.
//
// Thread safety: an Agent serves one environment and one thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/env/tracking_env.h"

namespace auvlab {

class Agent {
 public:
  virtual ~Agent() = default;
  virtual std::string name() const = 0;
  virtual void beginEpisode(const TrackingEnv& /*env*/, std::uint64_t /*seed*/) {}
  virtual HybridAction act(const TrackingEnv& env) = 0;
  virtual void endEpisode(const EpisodeRecord& /*record*/) {}
};

/// Pure pursuit of the nearest uncaptured target (sensed position): turn toward it, yaw first, then
/// pitch, and run at full speed when it lies ahead. It knows nothing of obstacles.
class GreedyAgent final : public Agent {
 public:
  std::string name() const override { return "greedy"; }
  HybridAction act(const TrackingEnv& env) override;
};

/// Uniform random hybrid actions from its own seeded stream.
class RandomAgent final : public Agent {
 public:
  std::string name() const override { return "random"; }
  void beginEpisode(const TrackingEnv& env, std::uint64_t seed) override;
  HybridAction act(const TrackingEnv& env) override;

 private:
  Rng rng_;
};

/// The names of the built-in agents.
std::vector<std::string> builtinAgentNames();
/// A built-in agent by name, or nullptr.
std::unique_ptr<Agent> makeBuiltinAgent(const std::string& name);

}  // namespace auvlab
