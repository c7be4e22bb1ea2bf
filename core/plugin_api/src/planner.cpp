#include "auvlab/plugin_api/planner.h"

#include <algorithm>
#include <cmath>

namespace auvlab {

double pathLength(const std::vector<Vec3>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

double pathClearance(const CollisionWorld& world, int query, const std::vector<Vec3>& path,
                     double resolution) {
  double clearance = std::numeric_limits<double>::infinity();
  auto at = [&](const Vec3& p) {
    const Iso3 X{Eigen::Translation3d(p)};
    clearance = std::min(clearance, world.inCollision(query, X) ? 0.0 : world.nearest(query, X).distance);
  };
  if (path.size() == 1) at(path[0]);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3 d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / resolution)));
    for (int k = (i == 1 ? 0 : 1); k <= n; ++k) at(path[i - 1] + d * (static_cast<double>(k) / n));
  }
  return clearance;
}

}  // namespace auvlab
