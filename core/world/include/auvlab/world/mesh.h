#pragma once
// Triangle meshes: loading through assimp, transforming, tiling and writing OBJ.

#include <memory>
#include <string>
#include <vector>

#include "auvlab/common/math.h"

namespace auvlab {

struct Aabb {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return (max.array() < min.array()).any(); }
  /// Distance from a point to the box (0 inside).
  double distance(const Vec3& p) const { return (min - p).cwiseMax(p - max).cwiseMax(0.0).norm(); }
  /// Distance between two boxes (0 when they overlap).
  double distance(const Aabb& o) const { return (min - o.max).cwiseMax(o.min - max).cwiseMax(0.0).norm(); }
};

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;

  Aabb bounds() const;
  std::size_t size() const { return triangles.size(); }
};

/// Meshes larger than this (m, any coordinate after scaling) are refused as a units or scale mistake.
inline constexpr double kMaxMeshCoordinate = 1e5;

/// What makes a mesh unusable, or "" when it is fine: a non-finite vertex, a face index out of range,
/// no triangle with non-zero area, or a bounding box beyond +-kMaxMeshCoordinate.
std::string meshProblem(const TriangleMesh& mesh);

/// Loads every mesh in FILE (Wavefront OBJ or STL, binary or ASCII; other extensions are refused) into
/// one triangle mesh, scaled per axis.
/// Identical vertices are joined (assimp otherwise triples an OBJ grid's vertices).
/// Throws ConfigError naming the file and what is wrong (unreadable, or meshProblem()).
TriangleMesh loadMesh(const std::string& file, const Vec3& scale = Vec3::Ones());

/// The mesh with every vertex mapped by X (p_W = X * p_M).
TriangleMesh transformMesh(const TriangleMesh& mesh, const Iso3& X);

/// Splits a mesh into square tiles of `tile_size` metres in x-y by triangle centroid. Each tile is a
/// mesh of its own (vertices re-indexed); empty tiles are dropped. Queries on a tiled seabed visit only
/// the tiles near the vehicle instead of one huge BVH. Triangles keep their order and vertex order
/// within a tile; `tile_of`, when given, receives the tile of each triangle of `mesh`.
std::vector<TriangleMesh> tileMesh(const TriangleMesh& mesh, double tile_size,
                                   std::vector<int>* tile_of = nullptr);

/// True when every edge of the mesh is shared by exactly two triangles: the mesh bounds a volume.
bool isClosedMesh(const TriangleMesh& mesh);

/// True when `p` lies inside the volume a closed mesh bounds (the parity of a ray's crossings); for a
/// mesh that is not closed, false. A distance query cannot tell: mesh distances are unsigned.
bool pointInsideClosedMesh(const TriangleMesh& mesh, const Vec3& p);

/// Writes a Wavefront OBJ (used by the asset generator).
void writeObj(const TriangleMesh& mesh, const std::string& file, const std::string& comment = "");

/// Exact distance from a point to a triangle (Ericson, Real-Time Collision Detection, 5.1.5); the
/// brute-force reference that the collision tests compare FCL against.
double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                             Vec3* closest = nullptr);

/// Squared distance between the segments p1-q1 and p2-q2 (Ericson, 5.1.9; a point when p == q).
double segmentSegmentDistanceSq(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2);

/// Exact distance between the segment p-q and the triangle a-b-c (0 when they cross).
double segmentTriangleDistance(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace auvlab
