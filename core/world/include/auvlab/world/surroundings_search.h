#pragma once
// The branch-and-bound search behind CollisionWorld::surroundings(), shared by every backend: visit
// candidates by the lower bound their bounding boxes give, and stop computing exact distances once no
// remaining box can beat the worst result still needed. Backends supply the candidates and the exact
// distance (which may use the limit to prune its own traversal). A candidate skipped is one whose exact
// distance would not have been below the limit, so a tighter skip bound changes no result.

#include <algorithm>
#include <functional>
#include <vector>

#include "auvlab/world/collision_world.h"

namespace auvlab {

struct SurroundingsCandidate {
  double lower_bound = 0.0;  // distance between bounding boxes: the order of the visit
  int object = -1;
  ObjectKind kind = ObjectKind::Obstacle;
  double skip_bound = 0.0;  // a tighter lower bound, if any: only skips, so the order stays the boxes'
};

/// `exact(object, limit)` returns the exact proximity, or a not-found one when farther than `limit`.
inline Surroundings searchSurroundings(std::vector<SurroundingsCandidate> candidates, double range,
                                       int max_obstacles,
                                       const std::function<Proximity(int object, double limit)>& exact) {
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.lower_bound < b.lower_bound || (a.lower_bound == b.lower_bound && a.object < b.object);
  });
  Surroundings out;
  for (const auto& c : candidates) {
    if (c.lower_bound > range) break;
    if (c.kind == ObjectKind::Seabed) {
      const double limit = std::min(range, out.seabed.distance);
      if (std::max(c.lower_bound, c.skip_bound) >= limit) continue;
      Proximity p = exact(c.object, limit);
      ++out.candidates_tested;
      if (p.found() && p.distance < out.seabed.distance) out.seabed = p;
    } else {
      if (max_obstacles <= 0) continue;
      const bool full = static_cast<int>(out.obstacles.size()) == max_obstacles;
      const double limit = full ? std::min(range, out.obstacles.back().distance) : range;
      if (std::max(c.lower_bound, c.skip_bound) >= limit) continue;
      Proximity p = exact(c.object, limit);
      ++out.candidates_tested;
      if (!p.found() || p.distance > range) continue;
      auto at =
          std::upper_bound(out.obstacles.begin(), out.obstacles.end(), p,
                           [](const Proximity& a, const Proximity& b) { return a.distance < b.distance; });
      out.obstacles.insert(at, p);
      if (static_cast<int>(out.obstacles.size()) > max_obstacles) out.obstacles.pop_back();
    }
  }
  return out;
}

}  // namespace auvlab
