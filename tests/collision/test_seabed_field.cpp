// The seabed as a height field: which seabeds are recognised as one, and that the distance read from
// the cells near the vehicle is FCL's on the whole seabed, bit for bit, on thousands of poses (near,
// far, in contact, over the ridge, on cell edges and corners, beyond the sensing range).
#include <gtest/gtest.h>

#include <map>

#include "auvlab/common/rng.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/world/height_field.h"
#include "auvlab/world/scene_assets.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {

TriangleMesh grid(int n, double step) {
  TriangleMesh m;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.vertices.emplace_back(i * step, j * step, 0.3 * std::sin(i + 2.0 * j));
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.triangles.emplace_back(a, b, d);
      m.triangles.emplace_back(a, d, c);
    }
  return m;
}

std::string whyNot(const TriangleMesh& m) {
  std::string why;
  const auto field = HeightField::detect(m, std::vector<int>(m.triangles.size(), 0), &why);
  return field ? "" : why;
}

/// The shipped seabed's height at each grid node, to place poses relative to the terrain.
struct NodeHeights {
  Vec3 origin;
  double step = 0;
  std::map<std::pair<long, long>, double> z;
  explicit NodeHeights(const TriangleMesh& m) {
    const Aabb box = m.bounds();
    const long n = std::lround(std::sqrt(static_cast<double>(m.vertices.size())));
    origin = box.min;
    step = (box.max.x() - box.min.x()) / static_cast<double>(n - 1);
    for (const auto& v : m.vertices)
      z[{std::lround((v.x() - origin.x()) / step), std::lround((v.y() - origin.y()) / step)}] = v.z();
  }
  double at(double x, double y) const {
    return z.at({std::lround((x - origin.x()) / step), std::lround((y - origin.y()) / step)});
  }
  double line(long i) const { return origin.x() + static_cast<double>(i) * step; }
};

/// Hull and sphere poses of every kind the test asks for, `count` of them.
std::vector<std::pair<Iso3, int>> samplePoses(const SceneAssets& assets, int count) {
  const NodeHeights h(*assets.seabed());
  Rng rng(41);
  std::vector<std::pair<Iso3, int>> poses;
  for (int k = 0; k < count; ++k) {
    double x = rng.uniform(-150, 150), y = rng.uniform(-150, 150);
    const int kind = k % 6;
    if (kind == 1) x = h.line(std::lround(rng.uniform(5, 175)));  // on a cell edge
    if (kind == 2) {                                              // on a grid node (a cell corner)
      x = h.line(std::lround(rng.uniform(5, 175)));
      y = h.line(std::lround(rng.uniform(5, 175)));
    }
    if (kind == 3) {  // along the ridge's crest line
      const double t = rng.uniform(-140, 140);
      x = t / std::hypot(1.0, 0.35);
      y = 20 - 0.35 * x;
    }
    // Contact and near (kinds 0-3), within the 40 m range (4), beyond it (5).
    const double above = kind == 5   ? rng.uniform(38, 70)
                         : kind == 4 ? rng.uniform(6, 40)
                                     : rng.uniform(-0.3, 6);
    const double pitch = (k % 11 == 0) ? kPi / 2 : rng.uniform(-0.6, 0.6);
    const Vec3 p(x, y, h.at(x, y) + above);
    const Iso3 X_WB = makePose(p, rotationFromYawPitch(rng.uniform(-kPi, kPi), pitch));
    if (k % 4 == 3)
      poses.emplace_back(Iso3(Eigen::Translation3d(p)), SceneAssets::kTargetQuery);
    else
      poses.emplace_back(X_WB * assets.X_BS(), SceneAssets::kHullQuery);
  }
  return poses;
}

/// The scene's seabed tiles alone, searched by cell (with the field) or as FCL objects (without).
std::unique_ptr<CollisionWorld> seabedWorld(const SceneAssets& assets, bool with_field) {
  auto world = makeFclCollisionWorld();
  std::vector<int> tile_of;
  for (const auto& tile : tileMesh(*assets.seabed(), assets.scene().seabed.tile_size_m, &tile_of))
    world->addObject(CollisionShape::triangles(std::make_shared<TriangleMesh>(tile)), Iso3::Identity(),
                     ObjectKind::Seabed, "tile", false);
  world->addQuery(assets.hullShape());
  world->addQuery(
      CollisionShape::sphere(assets.scene().targets.radius_m + assets.scene().targets.clearance_margin_m));
  world->update();
  std::string why;
  if (with_field) {
    EXPECT_TRUE(world->useSeabedHeightField(HeightField::detect(*assets.seabed(), tile_of, &why))) << why;
  }
  return world;
}

}  // namespace

TEST(SeabedHeightField, ShippedSeabedIsAGridOfTwoTrianglesPerCell) {
  const auto assets = SceneAssets::build(loadScene(sourcePath("scenes/tracking_9d.yaml")));
  std::string why;
  const auto field =
      HeightField::detect(*assets->seabed(), std::vector<int>(assets->seabed()->size(), 0), &why);
  ASSERT_TRUE(field) << why;
  EXPECT_EQ(field->cellsX(), 180);
  EXPECT_EQ(field->cellsY(), 180);
  EXPECT_EQ(assets->seabedQuery().rfind("height field of 180 x 180 cells", 0), 0u) << assets->seabedQuery();
}

TEST(SeabedHeightField, MeshesThatAreNotHeightFieldsAreRefusedWithTheReason) {
  EXPECT_EQ(whyNot(grid(6, 2.0)), "");
  TriangleMesh off_grid = grid(6, 2.0);
  off_grid.vertices[8].x() += 0.7;
  EXPECT_EQ(whyNot(off_grid), "vertices not on a regular x-y grid");
  TriangleMesh overlapping = grid(6, 2.0);
  overlapping.triangles[1] = Eigen::Vector3i(0, 1, 6);  // the cell's second triangle over its first
  EXPECT_EQ(whyNot(overlapping), "a cell whose two triangles overlap");
  TriangleMesh doubled = grid(6, 2.0);
  doubled.vertices.push_back(doubled.vertices[3] + Vec3(0, 0, 1));  // an overhang: two heights at a node
  EXPECT_NE(whyNot(doubled).find("heights not single-valued"), std::string::npos) << whyNot(doubled);
  TriangleMesh rotated = transformMesh(grid(6, 2.0), makePose(Vec3::Zero(), rotationFromYawPitch(0.5, 0)));
  EXPECT_EQ(whyNot(rotated), "vertices not on a regular x-y grid");
  EXPECT_NE(whyNot(loadMesh(sourcePath("meshes/rock_a.obj"))), "");
}

TEST(SeabedHeightField, DistanceByCellIsFclsOnTheWholeSeabedBitForBit) {
  const auto assets = SceneAssets::build(loadScene(sourcePath("scenes/tracking_9d.yaml")));
  ASSERT_EQ(assets->seabedQuery().rfind("height field", 0), 0u);
  const auto by_cell = seabedWorld(*assets, true);
  const auto tiled = seabedWorld(*assets, false);
  auto whole = makeFclCollisionWorld();
  whole->addObject(CollisionShape::triangles(assets->seabed()), Iso3::Identity(), ObjectKind::Seabed,
                   "seabed", false);
  whole->addQuery(assets->hullShape());
  whole->addQuery(
      CollisionShape::sphere(assets->scene().targets.radius_m + assets->scene().targets.clearance_margin_m));
  whole->update();
  int differing = 0, found = 0, near = 0;
  for (const auto& [X_WQ, query] : samplePoses(*assets, 3000)) {
    for (const double range : {40.0, 6.0}) {
      const Proximity a = by_cell->surroundings(query, X_WQ, range, 0).seabed;
      const Proximity b = tiled->surroundings(query, X_WQ, range, 0).seabed;
      // In contact FCL reports -1 (0 here) for a capsule, leaves a sphere's distance unset (a tiny
      // value from the stack), and leaves the points undefined: contact is inCollision()'s business.
      const bool contact = b.distance < 1e-300;
      const bool same =
          a.found() == b.found() && a.object == b.object &&
          (contact ? a.distance < 1e-300
                   : a.distance == b.distance && a.p_W_object == b.p_W_object && a.p_W_query == b.p_W_query);
      if (!same && ++differing <= 5)
        ADD_FAILURE() << "pose at " << X_WQ.translation().transpose() << ", range " << range << ": by cell "
                      << a.distance << " at " << a.p_W_object.transpose() << ", FCL " << b.distance << " at "
                      << b.p_W_object.transpose();
      if (range == 40.0) {
        const Proximity c = by_cell->nearest(query, X_WQ), d = tiled->nearest(query, X_WQ);
        if (!(c.distance == d.distance || (c.distance < 1e-300 && d.distance < 1e-300)) && ++differing <= 5)
          ADD_FAILURE() << "nearest() at " << X_WQ.translation().transpose() << ": by cell " << c.distance
                        << ", FCL " << d.distance;
      }
      // Against one BVH over the whole mesh, within FCL's GJK tolerance (1e-6).
      const Proximity w = whole->nearest(query, X_WQ);
      if (a.found()) {
        ++found;
        near += a.distance < 6.0;
        EXPECT_NEAR(a.distance, w.distance, 1e-6);
      } else {
        EXPECT_GE(w.distance, range - 1e-6);
      }
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(found, 3000) << "the sample must reach the seabed";
  EXPECT_GT(near, 2000) << "the sample must be dense near the seabed";
}

TEST(SeabedHeightField, ALoadedMeshThatIsNotAHeightFieldKeepsTheGeneralPath) {
  // The shipped seabed turned by 30 degrees about z: the same surface, no longer on an x-y grid.
  SceneConfig scene = loadScene(sourcePath("scenes/tracking_9d.yaml"));
  scene.seabed.pose.rpy_deg = Vec3(0, 0, 30);
  const auto assets = SceneAssets::build(scene);
  const auto unturned = SceneAssets::build(loadScene(sourcePath("scenes/tracking_9d.yaml")));
  EXPECT_EQ(assets->seabedQuery().rfind("whole mesh, ", 0), 0u) << assets->seabedQuery();
  EXPECT_NE(assets->seabedQuery().find("not a height field: vertices not on a regular x-y grid"),
            std::string::npos);
  const auto world = assets->makeCollisionWorld();
  const auto tiled = seabedWorld(*assets, false);
  for (const auto& [X_WQ, query] : samplePoses(*unturned, 300)) {
    const Proximity a = world->surroundings(query, X_WQ, 40.0, 0).seabed;
    const Proximity b = tiled->surroundings(query, X_WQ, 40.0, 0).seabed;
    EXPECT_EQ(a.distance, b.distance);
    EXPECT_EQ(a.p_W_object, b.p_W_object);
  }
}
