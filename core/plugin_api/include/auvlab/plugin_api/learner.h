#pragma once
// The learning role. A Learner acts on the observation alone (a span of the features its layout names,
// each in [0, 1]; recurrent state stays inside it), observes transitions, updates itself, and saves and
// restores everything needed to continue training exactly. It is handed nothing of the world: its
// factory gets its parameters and the observation's layout (plugin_api/registry.h, LearnerContext).
// Learners are plugins (learners/); `auvlab train` and the Python module drive them through this
// interface only, and the runner evaluates one as an Agent (plugin_api/learner_agent.h).
//
// Thread safety: one instance per thread. Building a learner changes no process-wide state: the job
// that runs it calls applyComputeSettings() once, before the learner acts.

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "auvlab/execution/hybrid_action.h"

namespace auvlab {

struct Transition {
  const std::vector<double>* observation = nullptr;
  HybridAction action;
  double reward = 0.0;
  const std::vector<double>* next_observation = nullptr;
  bool terminal = false;    // the episode ended in a terminal state (bootstrap with 0)
  bool truncated = false;   // ended by the step limit (bootstrap from next_observation)
  bool overridden = false;  // the supervisor executed `action` in place of the learner's own
};

/// What one episode of training produced, for episodes.csv and the progress line.
using LearnerStats = std::map<std::string, double>;

class Learner {
 public:
  virtual ~Learner() = default;
  virtual std::string name() const = 0;
  /// Sets the process-wide compute state the learner's numbers were measured with (thread counts,
  /// denormal flushing). Called by the job that runs the learner, not by its constructor, so a second
  /// learner in the process (a test, the Python module) does not change the first one's.
  virtual void applyComputeSettings() const {}
  /// An episode seeded `seed` begins (after the environment's reset): recurrent state starts again.
  virtual void beginEpisode(std::uint64_t /*seed*/) {}
  /// The hybrid action for this step's observation (exploring while training).
  virtual HybridAction act(std::span<const double> observation) = 0;
  /// Training: explore and learn. Evaluation: greedy (epsilon 0, no action noise), no updates.
  virtual void setTraining(bool training) = 0;
  virtual void observe(const Transition& transition) = 0;
  /// One optimization step when the learner is ready; returns the number of gradient updates done.
  virtual int update() = 0;
  /// Statistics of the episode just finished (epsilon, losses, mean Q, expert usage, ...); the keys
  /// are fixed for a learner, so they can be CSV columns.
  virtual LearnerStats episodeStats() = 0;
  /// Everything needed to continue exactly: networks, targets, optimizers, replay, RNG, counters.
  virtual void save(const std::string& directory) const = 0;
  virtual void load(const std::string& directory) = 0;
};

}  // namespace auvlab
