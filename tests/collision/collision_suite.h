#pragma once
// The backend-agnostic collision suite (in the manner of tesseract_collision's unit tests): every
// CollisionWorld backend must pass the same checks against analytic values and a brute-force mesh
// reference. A backend joins by adding its factory to the INSTANTIATE_TEST_SUITE_P list.

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "auvlab/common/rng.h"
#include "auvlab/world/collision_world.h"

namespace auvlab::test {

struct Backend {
  std::string name;
  std::function<std::unique_ptr<CollisionWorld>()> make;
};

inline std::string backendName(const testing::TestParamInfo<Backend>& info) {
  return info.param.name;
}

/// A wavy terrain patch as a mesh (the brute-force reference iterates its triangles).
inline TriangleMesh wavyTerrain(int n = 41, double half = 20.0) {
  TriangleMesh m;
  const double step = 2 * half / (n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -half + i * step, y = -half + j * step;
      m.vertices.emplace_back(x, y, 2.0 * std::sin(x / 4.0) * std::cos(y / 5.0));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      m.triangles.emplace_back(a, a + 1, a + n + 1);
      m.triangles.emplace_back(a, a + n + 1, a + n);
    }
  return m;
}

inline double bruteForceDistance(const TriangleMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles)
    best = std::min(best, pointTriangleDistance(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]));
  return best;
}

class CollisionSuite : public testing::TestWithParam<Backend> {};

TEST_P(CollisionSuite, SphereSphereDistanceIsAnalytic) {
  auto w = GetParam().make();
  w->addObject(CollisionShape::sphere(2.0), makePose(Vec3(10, 0, 0), Mat3::Identity()), ObjectKind::Obstacle,
               "s", false);
  const int q = w->addQuery(CollisionShape::sphere(0.5));
  w->update();
  Rng rng(1);
  for (int i = 0; i < 50; ++i) {
    const Vec3 p(rng.uniform(-5, 25), rng.uniform(-10, 10), rng.uniform(-10, 10));
    const double expected = (p - Vec3(10, 0, 0)).norm() - 2.5;
    const Iso3 X = makePose(p, Mat3::Identity());
    if (expected > 1e-3) {
      const Proximity n = w->nearest(q, X);
      EXPECT_NEAR(n.distance, expected, 1e-6);
      EXPECT_NEAR((n.p_W_object - Vec3(10, 0, 0)).norm(), 2.0, 1e-5);  // nearest point lies on the surface
      EXPECT_FALSE(w->inCollision(q, X));
    } else if (expected < -1e-3) {
      EXPECT_TRUE(w->inCollision(q, X));
    }
  }
}

TEST_P(CollisionSuite, SphereBoxDistanceIsAnalytic) {
  auto w = GetParam().make();
  const Vec3 half(2, 1, 3);
  w->addObject(CollisionShape::box(2 * half), Iso3::Identity(), ObjectKind::Obstacle, "box", false);
  const int q = w->addQuery(CollisionShape::sphere(0.25));
  w->update();
  Rng rng(2);
  for (int i = 0; i < 60; ++i) {
    const Vec3 p(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-6, 6));
    const double outside = (p.cwiseAbs() - half).cwiseMax(0.0).norm();
    if (outside <= 0) continue;
    const double expected = outside - 0.25;
    const Iso3 X = makePose(p, Mat3::Identity());
    if (expected > 1e-3) {
      EXPECT_NEAR(w->nearest(q, X).distance, expected, 1e-5) << p.transpose();
      EXPECT_FALSE(w->inCollision(q, X));
    } else if (expected < -1e-3) {
      EXPECT_TRUE(w->inCollision(q, X));
    }
  }
}

TEST_P(CollisionSuite, SphereAbovePlaneMeshIsAnalytic) {
  auto m = std::make_shared<TriangleMesh>();
  m->vertices = {Vec3(-50, -50, -10), Vec3(50, -50, -10), Vec3(50, 50, -10), Vec3(-50, 50, -10)};
  m->triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)};
  auto w = GetParam().make();
  w->addObject(CollisionShape::triangles(m), Iso3::Identity(), ObjectKind::Seabed, "plane", false);
  const int q = w->addQuery(CollisionShape::sphere(0.5));
  w->update();
  for (double z : {-9.0, -5.0, 0.0, 20.0}) {
    const Iso3 X = makePose(Vec3(3, -7, z), Mat3::Identity());
    EXPECT_NEAR(w->nearest(q, X).distance, z + 10 - 0.5, 1e-6);
    const Surroundings s = w->surroundings(q, X, 40.0, 2);
    ASSERT_TRUE(s.seabed.found());
    EXPECT_NEAR(s.seabed.distance, z + 10 - 0.5, 1e-6);
    EXPECT_NEAR(s.seabed.p_W_object.z(), -10.0, 1e-6);
  }
  EXPECT_TRUE(w->inCollision(q, makePose(Vec3(0, 0, -10.2), Mat3::Identity())));
  // Out of range: nothing sensed.
  EXPECT_FALSE(w->surroundings(q, makePose(Vec3(0, 0, 35), Mat3::Identity()), 40.0, 2).seabed.found());
}

TEST_P(CollisionSuite, MeshDistanceMatchesBruteForceReference) {
  const TriangleMesh terrain = wavyTerrain();
  auto w = GetParam().make();
  // The terrain as tiles, as scenes load a seabed: the minimum over tiles is the mesh distance.
  for (const auto& tile : tileMesh(terrain, 7.0))
    w->addObject(CollisionShape::triangles(std::make_shared<TriangleMesh>(tile)), Iso3::Identity(),
                 ObjectKind::Seabed, "tile", false);
  const double r = 0.3;
  const int q = w->addQuery(CollisionShape::sphere(r));
  w->update();
  Rng rng(3);
  int checked = 0, colliding = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-3, 8));
    const double expected = bruteForceDistance(terrain, p) - r;
    const Iso3 X = makePose(p, Mat3::Identity());
    if (expected > 1e-3) {
      // Surfaces only: a centre below the terrain is "outside" for an unsigned mesh distance too.
      const Surroundings s = w->surroundings(q, X, 30.0, 0);
      ASSERT_TRUE(s.seabed.found());
      EXPECT_NEAR(s.seabed.distance, expected, 1e-5) << p.transpose();
      EXPECT_NEAR(w->nearest(q, X).distance, expected, 1e-5);
      EXPECT_FALSE(w->inCollision(q, X));
      ++checked;
    } else if (expected < -1e-3) {
      EXPECT_TRUE(w->inCollision(q, X)) << p.transpose();
      ++colliding;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(colliding, 5);
}

TEST_P(CollisionSuite, NearestPointsLieOnBothShapesInTheWorldFrame) {
  // A posed mesh (rotated and moved) and posed primitives, against sphere, capsule and box queries.
  auto pyramid = std::make_shared<TriangleMesh>();
  pyramid->vertices = {Vec3(-5, -5, -1), Vec3(5, -5, -1), Vec3(5, 5, -1), Vec3(-5, 5, -1), Vec3(0, 0, 3)};
  pyramid->triangles = {Eigen::Vector3i(0, 2, 1), Eigen::Vector3i(0, 3, 2), Eigen::Vector3i(0, 1, 4),
                        Eigen::Vector3i(1, 2, 4), Eigen::Vector3i(2, 3, 4), Eigen::Vector3i(3, 0, 4)};
  const Iso3 X_WO =
      makePose(Vec3(1, 2, -3), Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix());
  const TriangleMesh posed = transformMesh(*pyramid, X_WO);
  const std::vector<CollisionShape> queries = {CollisionShape::sphere(0.5), CollisionShape::capsule(0.3, 1.0),
                                               CollisionShape::box(Vec3(1, 0.5, 0.5))};
  for (int object = 0; object < 2; ++object) {
    auto w = GetParam().make();
    if (object == 0)
      w->addObject(CollisionShape::triangles(pyramid), X_WO, ObjectKind::Obstacle, "pyramid", false);
    else
      w->addObject(CollisionShape::sphere(1.0), X_WO, ObjectKind::Obstacle, "ball", false);
    std::vector<int> q;
    for (const auto& shape : queries) q.push_back(w->addQuery(shape));
    w->update();
    Rng rng(6);
    for (int i = 0; i < 20; ++i) {
      const Iso3 X_WQ = makePose(Vec3(rng.uniform(6, 12), rng.uniform(-8, 8), rng.uniform(-4, 9)),
                                 rotationFromYawPitch(rng.uniform(-3, 3), rng.uniform(-1, 1)));
      for (std::size_t k = 0; k < q.size(); ++k) {
        const Proximity p = w->nearest(q[k], X_WQ);
        ASSERT_TRUE(p.found());
        EXPECT_NEAR((p.p_W_object - p.p_W_query).norm(), p.distance, 1e-4)
            << "query " << k << " object " << object;
        const double on_object = object == 0 ? bruteForceDistance(posed, p.p_W_object)
                                             : std::abs((p.p_W_object - X_WO.translation()).norm() - 1.0);
        EXPECT_NEAR(on_object, 0.0, 1e-4) << "query " << k << " object " << object;
      }
    }
  }
}

TEST_P(CollisionSuite, SurroundingsReturnsTheNearestObstaclesInOrder) {
  auto w = GetParam().make();
  for (int i = 0; i < 10; ++i)
    w->addObject(CollisionShape::sphere(1.0), makePose(Vec3(5.0 * (i + 1), 0, 0), Mat3::Identity()),
                 ObjectKind::Obstacle, "s" + std::to_string(i), false);
  const int q = w->addQuery(CollisionShape::sphere(0.5));
  w->update();
  const Surroundings s = w->surroundings(q, Iso3::Identity(), 17.0, 3);
  ASSERT_EQ(s.obstacles.size(), 3u);
  EXPECT_NEAR(s.obstacles[0].distance, 3.5, 1e-6);
  EXPECT_NEAR(s.obstacles[1].distance, 8.5, 1e-6);
  EXPECT_NEAR(s.obstacles[2].distance, 13.5, 1e-6);
  EXPECT_EQ(w->objectName(s.obstacles[0].object), "s0");
  EXPECT_EQ(w->surroundings(q, Iso3::Identity(), 10.0, 5).obstacles.size(), 2u);  // range limits the list
}

TEST_P(CollisionSuite, MovingObstaclesAndClonesAreIndependent) {
  auto w = GetParam().make();
  const int id =
      w->addObject(CollisionShape::box(Vec3(2, 2, 2)), Iso3::Identity(), ObjectKind::Obstacle, "m", true);
  const int q = w->addQuery(CollisionShape::sphere(0.5));
  w->update();
  auto copy = w->clone();
  EXPECT_TRUE(w->inCollision(q, Iso3::Identity()));
  w->setPose(id, makePose(Vec3(10, 0, 0), Mat3::Identity()));
  w->update();
  EXPECT_FALSE(w->inCollision(q, Iso3::Identity()));
  EXPECT_NEAR(w->nearest(q, Iso3::Identity()).distance, 8.5, 1e-6);
  EXPECT_TRUE(copy->inCollision(q, Iso3::Identity())) << "a clone keeps its own poses";
}

TEST_P(CollisionSuite, UnderSeabedTellsPointsBeneathTheTerrain) {
  const TriangleMesh terrain = wavyTerrain();
  auto w = GetParam().make();
  w->addObject(CollisionShape::triangles(std::make_shared<TriangleMesh>(terrain)), Iso3::Identity(),
               ObjectKind::Seabed, "seabed", false);
  w->addObject(CollisionShape::box(Vec3(4, 4, 1)), makePose(Vec3(0, 0, 6), Mat3::Identity()),
               ObjectKind::Obstacle, "roof", false);  // an obstacle overhead does not count
  w->update();
  for (double x : {-10.0, -3.0, 0.0, 4.5, 12.0}) {
    const double surface = 2.0 * std::sin(x / 4.0) * std::cos(0.0);
    EXPECT_TRUE(w->underSeabed(Vec3(x, 0, surface - 0.5), 20.0)) << x;
    EXPECT_FALSE(w->underSeabed(Vec3(x, 0, surface + 0.5), 20.0)) << x;
  }
}

TEST_P(CollisionSuite, SweptSphereCatchesTunnelling) {
  auto w = GetParam().make();
  w->addObject(CollisionShape::box(Vec3(0.2, 10, 10)), Iso3::Identity(), ObjectKind::Obstacle, "wall", false);
  w->update();
  EXPECT_TRUE(w->sweptSphereInCollision(Vec3(-1, 0, 0), Vec3(1, 0, 0), 0.05));
  EXPECT_FALSE(w->sweptSphereInCollision(Vec3(-2, 0, 0), Vec3(-1, 0, 0), 0.05));
}

}  // namespace auvlab::test
