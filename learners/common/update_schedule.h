#pragma once
// When an off-policy learner trains, as Stable-Baselines3 spells it (`train_freq`, `gradient_steps`):
// after `warmup_steps` transitions are in the replay, `gradient_steps` gradient updates every
// `train_every` environment steps. The paper's Algorithm 1 (and the default) is 1/1: one update of one
// minibatch per environment step. Larger `train_every` trades sample efficiency for wall time; the
// measured effect is in docs/baselines.md ("Update-to-data ratio").
//
// Thread safety: a value type, immutable once built.

#include <vector>

#include "auvlab/plugin_api/typed_params.h"

namespace auvlab::learning {

struct UpdateSchedule {
  long warmup_steps = 1;
  long train_every = 1;
  long gradient_steps = 1;

  /// Updates due now, after the `env_steps`-th environment step, with `held` transitions in the replay.
  int due(long env_steps, long held) const {
    if (held < warmup_steps || env_steps % train_every != 0) return 0;
    return static_cast<int>(gradient_steps);
  }
};

template <class V>
void describe(V& v, UpdateSchedule& s) {
  v.field("warmup_steps", s.warmup_steps,
          {.min = 1, .max = 10000000, .doc = "transitions collected before the first update"});
  v.field("train_every", s.train_every,
          {.min = 1, .max = 1000, .doc = "environment steps between training rounds"});
  v.field("gradient_steps", s.gradient_steps,
          {.min = 1, .max = 1000, .doc = "gradient updates per training round"});
}

}  // namespace auvlab::learning
