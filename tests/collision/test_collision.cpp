// The collision suite on every backend, plus checks specific to auvlab's scenes: the tiled seabed
// agrees with the untiled mesh, and Bullet's contact agrees with FCL's collision on the same poses.
#include <gtest/gtest.h>

#include "auvlab/plugin_api/registry.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/world/scene_assets.h"
#include "auvlab/world/vehicle.h"
#include "collision/collision_suite.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
/// The bullet backend comes from its plugin, loaded by name as users load it.
std::unique_ptr<CollisionWorld> makeBulletFromPlugin() {
  static PluginRegistry registry;
  return registry.collisionFactory("bullet")();
}
}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, CollisionSuite,
                         testing::Values(Backend{"fcl", &makeFclCollisionWorld},
                                         Backend{"bullet", &makeBulletFromPlugin}),
                         backendName);

TEST(SeabedTiles, TiledDistanceEqualsWholeMeshDistance) {
  const SceneConfig scene = loadScene(sourcePath("scenes/tracking_9d.yaml"));
  auto assets = SceneAssets::build(scene);
  ASSERT_GE(assets->seabed()->size(), 50000u) << "the shipped seabed must have at least 50k triangles";
  ASSERT_GE(assets->seabedTileCount(), 16);
  auto whole = makeFclCollisionWorld();
  whole->addObject(CollisionShape::triangles(assets->seabed()), Iso3::Identity(), ObjectKind::Seabed,
                   "seabed", false);
  const int q = whole->addQuery(CollisionShape::sphere(0.5));
  whole->update();
  auto tiled = makeFclCollisionWorld();
  for (const auto& tile : tileMesh(*assets->seabed(), scene.seabed.tile_size_m))
    tiled->addObject(CollisionShape::triangles(std::make_shared<TriangleMesh>(tile)), Iso3::Identity(),
                     ObjectKind::Seabed, "tile", false);
  const int qt = tiled->addQuery(CollisionShape::sphere(0.5));
  tiled->update();
  Rng rng(4);
  for (int i = 0; i < 40; ++i) {
    const Iso3 X = makePose(Vec3(rng.uniform(-140, 140), rng.uniform(-140, 140), rng.uniform(-30, -5)),
                            Mat3::Identity());
    const double d = whole->nearest(q, X).distance;
    const Surroundings s = tiled->surroundings(qt, X, 100.0, 0);
    ASSERT_TRUE(s.seabed.found());
    EXPECT_NEAR(s.seabed.distance, d, 1e-6);
    EXPECT_LE(s.candidates_tested, assets->seabedTileCount() / 2)
        << "branch and bound should prune most tiles";
  }
}

TEST(BulletVsFcl, ContactAgreesWithCollisionOnTheSamePoses) {
  // For random hull poses over the shipped seabed we find, by bisection on FCL's collide(), the height
  // at which the hull first touches the terrain, then ask both libraries 5 cm above and below it.
  const SceneConfig scene = loadScene(sourcePath("scenes/tracking_9d.yaml"));
  auto assets = SceneAssets::build(scene);
  auto world = makeFclCollisionWorld();
  world->addObject(CollisionShape::triangles(assets->seabed()), Iso3::Identity(), ObjectKind::Seabed,
                   "seabed", false);
  const int q = world->addQuery(assets->hullShape());
  world->update();
  VehicleDynamics vehicle(scene.auv, assets->bulletTerrain(), 0.1);
  Rng rng(5);
  int agreements = 0;
  for (int i = 0; i < 40; ++i) {
    const double x = rng.uniform(-140, 140), y = rng.uniform(-140, 140);
    const double yaw = rng.uniform(-kPi, kPi), pitch = rng.uniform(-0.5, 0.5);
    const Mat3 R = rotationFromYawPitch(yaw, pitch);
    auto collides = [&](double z) {
      return world->inCollision(q, makePose(Vec3(x, y, z), R) * assets->X_BS());
    };
    // Walk down from the surface until contact, then bisect between contact (lo) and free (hi).
    double z = 0.0;
    while (z > -90 && !collides(z)) z -= 0.5;
    if (z <= -90) continue;
    double lo = z, hi = z + 0.5;
    for (int k = 0; k < 30; ++k) {
      const double mid = 0.5 * (lo + hi);
      (collides(mid) ? lo : hi) = mid;
    }
    for (double offset : {0.05, -0.05}) {
      const double zz = hi + offset;
      vehicle.reset(Vec3(x, y, zz), yaw, pitch);
      const bool fcl_hit = collides(zz);
      EXPECT_EQ(fcl_hit, offset < 0);
      EXPECT_EQ(vehicle.bulletContact(), fcl_hit) << "pose " << x << " " << y << " " << zz;
      agreements += vehicle.bulletContact() == fcl_hit;
    }
  }
  EXPECT_GE(agreements, 60);
}
