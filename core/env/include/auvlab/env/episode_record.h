#pragma once
// What one episode of the tracking MDP came to (a row of episodes.csv): the environment fills it, an
// agent adds what it knows (the supervisor's interventions) and sees it when the episode ends.
//
// Thread safety: plain values.

namespace auvlab {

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

}  // namespace auvlab
