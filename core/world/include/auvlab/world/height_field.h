#pragma once
// A seabed mesh recognised as a height field: its vertices on a regular x-y grid, one per grid node
// (heights single-valued), two triangles per cell. It indexes the seabed's triangles by cell, so a
// query reads only the cells near the vehicle: blocks of cells and cells are visited by the distance
// between their bounding boxes and the query's, and a triangle by its exact distance, until the bound
// proves that no other triangle can be nearer. The boxes are those of the actual vertices, so the
// search does not rely on the grid being exact.
//
// Thread safety: immutable after detect(); safe to share between threads.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/world/mesh.h"

namespace auvlab {

/// A triangle that may be nearest, with a lower bound of its distance.
struct HeightFieldCandidate {
  double lower_bound = 0.0;
  int triangle = -1;  // index into HeightField::triangle()
};

class HeightField {
 public:
  /// One triangle of the field, its vertices in the mesh's order, and the seabed object holding it.
  struct Triangle {
    std::array<Vec3, 3> p_W;
    int object = -1;
  };

  /// The field of `mesh_W` (world frame), or nullptr with the reason in `why_not` when the mesh is not
  /// a height field. `object_of[t]` names the collision object that holds triangle t.
  static std::shared_ptr<const HeightField> detect(const TriangleMesh& mesh_W,
                                                   const std::vector<int>& object_of, std::string* why_not);

  /// One line for `validate`: the grid's size and cell size.
  std::string describe() const;
  int cellsX() const { return nx_; }
  int cellsY() const { return ny_; }
  const Triangle& triangle(int i) const { return triangles_[static_cast<std::size_t>(i)]; }

  /// The triangles that may be nearest to a capsule (the points within `radius` of the segment a-b; a
  /// sphere when a == b) among those nearer than `limit`: every triangle whose exact distance lies
  /// within `slack` (relative: slack (1 + smallest)) of the smallest, and below `limit`, ascending by
  /// (lower bound, index). Returns that bound: a triangle left out is farther than it.
  double nearCapsule(const Vec3& a_W, const Vec3& b_W, double radius, double limit, double slack,
                     std::vector<HeightFieldCandidate>* out) const;

 private:
  struct Search;
  int nx_ = 0, ny_ = 0;  // cells along x and y
  int bx_ = 0, by_ = 0;  // blocks of kBlock x kBlock cells
  double x0_ = 0, y0_ = 0, dx_ = 0, dy_ = 0;
  std::vector<Triangle> triangles_;  // two per cell, cell (i, j) at 2 (j nx + i)
  std::vector<Aabb> cell_box_;
  std::vector<Aabb> block_box_;
  static constexpr int kBlock = 8;
};

}  // namespace auvlab
