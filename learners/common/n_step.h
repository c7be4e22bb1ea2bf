#pragma once
// n-step returns for replay learners (Sutton and Barto 2018, Sec. 7.1; Hessel et al. 2018, Rainbow):
// consecutive one-step transitions of an episode become (s_t, a_t, R, s_{t+n}, discount) with
// R = sum_{i<n} gamma^i r_{t+i} and discount gamma^n, or 0 when the episode ended in a terminal state
// within the n steps. At an episode's end every pending step is emitted with what is left of it.
// n = 1 gives the one-step target r + gamma (1 - done) max Q(s').
//
// Thread safety: one thread at a time. Nothing is pending between episodes, so checkpoints taken at
// episode boundaries need not save it.

#include <cmath>
#include <deque>
#include <vector>

#include "auvlab/plugin_api/learner.h"

namespace auvlab::learning {

class NStepAccumulator {
 public:
  NStepAccumulator(int n, double gamma) : n_(n), gamma_(gamma) {}

  /// Adds one environment step; calls emit(obs, action, stored, R, next_obs, discount, overridden) for
  /// each finished one. `stored` is what the learner keeps of the action (its c, or a continuous
  /// vector); `overridden` is the first step's (its action is the one stored).
  template <class Emit>
  void push(const Transition& t, std::vector<double> stored, Emit&& emit) {
    pending_.push_back({*t.observation, t.action, std::move(stored), t.reward, t.overridden});
    const bool ended = t.terminal || t.truncated;
    if (!ended && static_cast<int>(pending_.size()) < n_) return;
    while (!pending_.empty()) {
      double ret = 0, g = 1;
      for (const auto& p : pending_) {
        ret += g * p.reward;
        g *= gamma_;
      }
      const Step& first = pending_.front();
      emit(first.obs, first.action, first.stored, ret, *t.next_observation, t.terminal ? 0.0 : g,
           first.overridden);
      pending_.pop_front();
      if (!ended) break;  // mid-episode: one full n-step transition per step
    }
  }
  bool empty() const { return pending_.empty(); }

 private:
  struct Step {
    std::vector<double> obs;
    HybridAction action;
    std::vector<double> stored;
    double reward;
    bool overridden;
  };
  int n_;
  double gamma_;
  std::deque<Step> pending_;
};

}  // namespace auvlab::learning
