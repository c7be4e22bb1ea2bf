#pragma once
// The execution layer's fallback supervisor. It wraps any agent: before an action is executed it
// predicts the vehicle over a short horizon with the dynamics model (the action, then holding course)
// and checks FCL clearance of the hull, inflated by the margin, and the workspace bounds. When the
// prediction is unsafe it overrides with a safe action: it follows an OMPL escape plan toward the
// target (escape and rejoin), or the first safe emergency maneuver, and hands control back as soon as
// the agent's own action is predicted safe again.
//
// Thread safety: one instance per environment and thread.

#include <memory>

#include "auvlab/agents/agent.h"
#include "auvlab/agents/planner_agent.h"

namespace auvlab {

class SupervisedAgent final : public Agent {
 public:
  SupervisedAgent(std::unique_ptr<Agent> inner, std::unique_ptr<Planner> escape_planner,
                  std::shared_ptr<const SceneAssets> assets);
  ~SupervisedAgent() override;
  std::string name() const override { return inner_->name() + "+supervisor"; }
  Agent& inner() { return *inner_; }
  void beginEpisode(const TrackingEnv& env, std::uint64_t seed) override;
  HybridAction act(const TrackingEnv& env) override;
  void fillRecord(EpisodeRecord& record) const override;
  void endEpisode(const EpisodeRecord& record) override { inner_->endEpisode(record); }

  /// What the predicted vehicle does after the first action.
  enum class Continuation { Hold, FollowEscape, Flee };
  /// Predicted steps (up to the horizon) that the inflated hull stays clear and inside the workspace
  /// when `action` is executed now and `then` after it.
  int predictedSafeSteps(const TrackingEnv& env, const HybridAction& action, Continuation then);
  int horizonSteps(const TrackingEnv& env) const;
  /// True when the action, then holding course, keeps the inflated hull clear over the horizon.
  bool predictedSafe(const TrackingEnv& env, const HybridAction& action) {
    return predictedSafeSteps(env, action, Continuation::Hold) >= horizonSteps(env);
  }
  /// Predictions skipped because the vehicle was provably far from everything (for benchmarks).

 private:
  struct Predictor;
  std::unique_ptr<Agent> inner_;
  std::unique_ptr<Planner> planner_;
  std::shared_ptr<const SceneAssets> assets_;
  std::unique_ptr<Predictor> predictor_;
  PathFollower escape_;
  Vec3 flee_goal_W_ = Vec3::Zero();
  bool overriding_ = false;
  int interventions_ = 0;
  int steps_overridden_ = 0;
  std::uint64_t seed_ = 0;
  int plans_ = 0;
};

}  // namespace auvlab
