// Generates auvlab's shipped assets, deterministically (seeded):
//   meshes/seabed_ridge_canyon.obj   a 320 m x 320 m seabed heightfield (181 x 181 vertices, 64,800
//                                     triangles): a ridge crossing the workspace, a canyon cut through it,
//                                     and fractal relief
//   meshes/rock_{a,b,c}.obj           unit boulders (perturbed icospheres, 1,280 triangles each)
//   meshes/seabed_flat.obj            a gently undulating small seabed for tests and the small scene
//   scenes/common/obstacles.yaml      rocks on the seabed and pillars rising from it (tens of obstacles)
//   scenes/common/obstacles_dense.yaml  the same plus more pillars, wrecks and drifting obstacles
// Usage: auvlab-assetgen --root DIR (the repository root)

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "auvlab/common/rng.h"
#include "auvlab/world/mesh.h"

using namespace auvlab;
namespace fs = std::filesystem;

namespace {

// Smooth value noise on an integer lattice, hashed from the lattice point and a seed.
double latticeValue(long i, long j, std::uint64_t seed) {
  Rng r(Rng::derive(seed, std::to_string(i) + "," + std::to_string(j)));
  return r.uniform(-1.0, 1.0);
}
double valueNoise(double x, double y, std::uint64_t seed) {
  const long i = static_cast<long>(std::floor(x)), j = static_cast<long>(std::floor(y));
  const double fx = x - i, fy = y - j;
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double sx = smooth(fx), sy = smooth(fy);
  const double a = latticeValue(i, j, seed), b = latticeValue(i + 1, j, seed);
  const double c = latticeValue(i, j + 1, seed), d = latticeValue(i + 1, j + 1, seed);
  return (a * (1 - sx) + b * sx) * (1 - sy) + (c * (1 - sx) + d * sx) * sy;
}
double fbm(double x, double y, std::uint64_t seed) {
  double sum = 0, amp = 1, freq = 1, norm = 0;
  for (int o = 0; o < 4; ++o) {
    sum += amp * valueNoise(x * freq, y * freq, seed + static_cast<std::uint64_t>(o));
    norm += amp;
    amp *= 0.5;
    freq *= 2.0;
  }
  return sum / norm;
}

double distanceToLine(double x, double y, double px, double py, double dx, double dy) {
  const double n = std::hypot(dx, dy);
  return std::abs((x - px) * dy / n - (y - py) * dx / n);
}

/// Seabed height z (m, world frame, negative down) of the ridge-and-canyon terrain.
double seabedHeight(double x, double y) {
  const double ridge = 24.0 * std::exp(-std::pow(distanceToLine(x, y, 0, 20, 1.0, -0.35) / 32.0, 2));
  const double canyon = -16.0 * std::exp(-std::pow(distanceToLine(x, y, 35, 0, 0.3, 1.0) / 11.0, 2));
  const double relief = 4.5 * fbm(x / 45.0, y / 45.0, 7);
  return std::max(-79.0, -62.0 + ridge + canyon + relief);
}

TriangleMesh heightfield(double half, int n, double (*height)(double, double)) {
  TriangleMesh m;
  const double step = 2 * half / (n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -half + i * step, y = -half + j * step;
      m.vertices.emplace_back(x, y, height(x, y));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.triangles.emplace_back(a, b, d);  // counter-clockwise seen from above: normals point up
      m.triangles.emplace_back(a, d, c);
    }
  return m;
}

double flatHeight(double x, double y) {
  return -40.0 + 1.5 * fbm(x / 30.0, y / 30.0, 3);
}

TriangleMesh rock(std::uint64_t seed) {
  // Icosahedron, subdivided three times, vertices pushed radially by smooth noise.
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  for (const Vec3& v :
       {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0), Vec3(0, -1, t), Vec3(0, 1, t),
        Vec3(0, -1, -t), Vec3(0, 1, -t), Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)})
    m.vertices.push_back(v.normalized());
  const int faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (const auto& f : faces) m.triangles.emplace_back(f[0], f[1], f[2]);
  for (int level = 0; level < 3; ++level) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      return mid[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& tri : m.triangles) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.emplace_back(tri[0], a, c);
      next.emplace_back(tri[1], b, a);
      next.emplace_back(tri[2], c, b);
      next.emplace_back(a, b, c);
    }
    m.triangles = next;
  }
  for (auto& v : m.vertices) {
    const double bump = 0.22 * fbm(2.0 * v.x() + 3 * v.z(), 2.0 * v.y() - v.z(), seed);
    v *= 1.0 + bump;
    v.z() *= 0.75;  // boulders are flatter than they are wide
  }
  return m;
}

std::string vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f]", v.x(), v.y(), v.z());
  return buf;
}

struct Placement {
  Vec3 p;
  double r;
};
bool farFromAll(const std::vector<Placement>& placed, const Vec3& p, double r, double gap) {
  for (const auto& q : placed)
    if (std::hypot(p.x() - q.p.x(), p.y() - q.p.y()) < r + q.r + gap) return false;
  return true;
}

void writeObstacles(const fs::path& file, bool dense) {
  Rng rng(dense ? 2024 : 2023);
  std::vector<Placement> placed;
  // Keep the AUV's start corner clear.
  placed.push_back({Vec3(-110, -110, 0), 12.0});
  std::ofstream out(file);
  out << "# Generated by tools/assetgen.cpp (auvlab-assetgen --root .); do not edit by hand.\n";
  out << "# Rocks rest on the seabed, pillars rise from it; heights follow the seabed mesh.\n";
  out << "obstacles:\n";
  const int rocks = dense ? 26 : 16;
  const int pillars = dense ? 22 : 12;
  const char* variants[] = {"rock_a", "rock_b", "rock_c"};
  for (int i = 0, tries = 0; i < rocks && tries < 5000; ++tries) {
    const Vec3 s(rng.uniform(3, 9), rng.uniform(3, 9), rng.uniform(3, 8));
    const double x = rng.uniform(-140, 140), y = rng.uniform(-140, 140);
    const double r = std::max(s.x(), s.y());
    if (!farFromAll(placed, Vec3(x, y, 0), r, 6)) continue;
    placed.push_back({Vec3(x, y, 0), r});
    const Vec3 p(x, y, seabedHeight(x, y) + 0.35 * s.z());
    out << "  - name: rock_" << i << "\n    type: mesh\n    mesh: ../../meshes/" << variants[i % 3]
        << ".obj\n    scale: " << vec(s) << "\n    pose: {position: " << vec(p) << ", rpy_deg: [0, 0, "
        << static_cast<int>(rng.uniform(0, 360)) << "]}\n";
    ++i;
  }
  for (int i = 0, tries = 0; i < pillars && tries < 5000; ++tries) {
    const double radius = rng.uniform(2.0, 5.0);
    const double x = rng.uniform(-130, 130), y = rng.uniform(-130, 130);
    if (!farFromAll(placed, Vec3(x, y, 0), radius, 8)) continue;
    placed.push_back({Vec3(x, y, 0), radius});
    const double bottom = seabedHeight(x, y) - 2.0;
    const double top = rng.uniform(-14.0, -4.0);
    out << "  - name: pillar_" << i << "\n    type: cylinder\n    radius_m: " << radius
        << "\n    length_m: " << (top - bottom)
        << "\n    pose: {position: " << vec(Vec3(x, y, 0.5 * (top + bottom))) << "}\n";
    ++i;
  }
  if (dense) {
    for (int i = 0, tries = 0; i < 4 && tries < 5000; ++tries) {
      const double x = rng.uniform(-120, 120), y = rng.uniform(-120, 120);
      if (!farFromAll(placed, Vec3(x, y, 0), 12, 6)) continue;
      placed.push_back({Vec3(x, y, 0), 12});
      out << "  - name: wreck_" << i << "\n    type: box\n    size: [22, 6, 7]\n    pose: {position: "
          << vec(Vec3(x, y, seabedHeight(x, y) + 2.5)) << ", rpy_deg: [0, 8, "
          << static_cast<int>(rng.uniform(0, 180)) << "]}\n";
      ++i;
    }
    for (int i = 0; i < 3; ++i) {
      const Vec3 p(rng.uniform(-90, 90), rng.uniform(-90, 90), rng.uniform(-30, -15));
      const Vec3 v(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0);
      out << "  - name: drifter_" << i
          << "\n    type: sphere\n    radius_m: 3.0\n    pose: {position: " << vec(p)
          << "}\n    motion: {type: drift, velocity_mps: " << vec(v) << "}\n";
    }
    out << "  - name: patrol_0\n    type: box\n    size: [4, 4, 4]\n    pose: {position: [-40, 40, -20]}\n"
        << "    motion: {type: waypoints, speed_mps: 0.5, waypoints: [[-40, 40, -20], [40, 40, -20], [40, "
           "-40, -20], "
           "[-40, -40, -20]]}\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  fs::path root = ".";
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--root") root = argv[i + 1];
  fs::create_directories(root / "meshes");
  fs::create_directories(root / "scenes" / "common");
  const TriangleMesh seabed = heightfield(160.0, 181, seabedHeight);
  writeObj(seabed, (root / "meshes" / "seabed_ridge_canyon.obj").string(),
           "auvlab seabed: ridge and canyon, 320 m x 320 m, generated by tools/assetgen.cpp");
  writeObj(heightfield(80.0, 41, flatHeight), (root / "meshes" / "seabed_flat.obj").string(),
           "auvlab small seabed, 160 m x 160 m, generated by tools/assetgen.cpp");
  const char* names[] = {"rock_a", "rock_b", "rock_c"};
  for (int i = 0; i < 3; ++i)
    writeObj(rock(100 + static_cast<std::uint64_t>(i)),
             (root / "meshes" / (std::string(names[i]) + ".obj")).string(),
             "auvlab unit boulder, generated by tools/assetgen.cpp");
  writeObstacles(root / "scenes" / "common" / "obstacles.yaml", false);
  writeObstacles(root / "scenes" / "common" / "obstacles_dense.yaml", true);
  std::cout << "seabed: " << seabed.triangles.size() << " triangles; assets written under " << root << "\n";
  return 0;
}
