// Tessellated primitives for display (world/display_mesh.h).
#include "auvlab/world/display_mesh.h"

#include <cmath>
#include <vector>

namespace auvlab {

namespace {

// A ring of `n` points of radius r at height z, appended to m; returns the index of the first.
int addRing(TriangleMesh& m, double r, double z, int n) {
  const int first = static_cast<int>(m.vertices.size());
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return first;
}

// Triangles between ring `lower` and the ring `upper` above it, facing outwards.
void joinRings(TriangleMesh& m, int lower, int upper, int n) {
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(lower + i, upper + j, upper + i);
    m.triangles.emplace_back(lower + i, lower + j, upper + j);
  }
}

// A fan from a ring to `tip`, facing up (a top cap) or down (a bottom cap).
void capRing(TriangleMesh& m, int ring, int n, const Vec3& tip, bool up) {
  const int c = static_cast<int>(m.vertices.size());
  m.vertices.push_back(tip);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    if (up)
      m.triangles.emplace_back(ring + i, ring + j, c);
    else
      m.triangles.emplace_back(ring + j, ring + i, c);
  }
}

}  // namespace

TriangleMesh displayMesh(const CollisionShape& s) {
  constexpr int n = 24;
  TriangleMesh m;
  switch (s.type) {
    case CollisionShape::Type::Mesh:
      return *s.mesh;
    case CollisionShape::Type::Box: {
      const Vec3 h = s.size / 2;
      for (int i = 0; i < 8; ++i)
        m.vertices.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
      const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                               {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        m.triangles.emplace_back(f[0], f[1], f[2]);
        m.triangles.emplace_back(f[0], f[2], f[3]);
      }
      return m;
    }
    case CollisionShape::Type::Cylinder: {
      const double h = s.length / 2;
      const int bottom = addRing(m, s.radius, -h, n), top = addRing(m, s.radius, h, n);
      joinRings(m, bottom, top, n);
      capRing(m, top, n, Vec3(0, 0, h), true);
      capRing(m, bottom, n, Vec3(0, 0, -h), false);
      return m;
    }
    case CollisionShape::Type::Sphere:
    case CollisionShape::Type::Capsule: {
      // Latitude rings; a capsule's hemispheres sit at +-length/2 along z, joined at the equator.
      const double h = s.type == CollisionShape::Type::Capsule ? s.length / 2 : 0.0;
      constexpr int lat = 8;
      std::vector<int> rings;
      for (int k = -lat + 1; k < lat; ++k) {
        const double phi = kPi / 2 * k / lat, r = s.radius * std::cos(phi), z = s.radius * std::sin(phi);
        if (k <= 0) rings.push_back(addRing(m, r, z - h, n));
        if (k > 0 || (k == 0 && h > 0)) rings.push_back(addRing(m, r, z + h, n));
      }
      for (std::size_t r = 0; r + 1 < rings.size(); ++r) joinRings(m, rings[r], rings[r + 1], n);
      capRing(m, rings.front(), n, Vec3(0, 0, -s.radius - h), false);
      capRing(m, rings.back(), n, Vec3(0, 0, s.radius + h), true);
      return m;
    }
  }
  return m;
}

}  // namespace auvlab
