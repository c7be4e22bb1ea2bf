#pragma once
// A learner evaluated as an agent: the runner's episodes (and the supervisor, which wraps agents) drive
// a Learner through the Agent interface, which hands it the observation only.
//
// Thread safety: as the learner (one environment, one thread).

#include <memory>
#include <string>

#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/learner.h"

namespace auvlab {

class LearnerAgent final : public Agent {
 public:
  /// Owns `learner`.
  explicit LearnerAgent(std::unique_ptr<Learner> learner) : owned_(std::move(learner)), learner_(*owned_) {}
  /// Borrows `learner`, which must outlive this agent.
  explicit LearnerAgent(Learner& learner) : learner_(learner) {}
  std::string name() const override { return learner_.name(); }
  void beginEpisode(const AgentView& /*env*/, std::uint64_t seed) override { learner_.beginEpisode(seed); }
  HybridAction act(const AgentView& env) override { return learner_.act(env.observation()); }
  Learner& learner() { return learner_; }

 private:
  std::unique_ptr<Learner> owned_;
  Learner& learner_;
};

}  // namespace auvlab
