#pragma once
// The immutable, shareable part of a scene: meshes in the world frame, the seabed tiles, a prototype
// collision world and the Bullet terrain. Built once (BVH construction of a large seabed takes
// hundreds of milliseconds) and shared by every environment instance, which clones what it mutates.
//
// Thread safety: immutable after build(); safe to share between threads.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/scene/scene_types.h"
#include "auvlab/world/collision_world.h"
#include "auvlab/world/vehicle.h"

namespace auvlab {

struct ObstacleAsset {
  std::string name;
  CollisionShape shape;
  Iso3 X_WO = Iso3::Identity();  // initial pose
  ObstacleMotionConfig motion;
  int object_id = -1;  // id in the collision world
};

/// The factory a SceneAssets uses to make its collision world (the backend), "fcl" by default.
using CollisionWorldFactory = std::function<std::unique_ptr<CollisionWorld>()>;

class SceneAssets {
 public:
  static std::shared_ptr<const SceneAssets> build(
      const SceneConfig& scene, const CollisionWorldFactory& factory = makeFclCollisionWorld);

  const SceneConfig& scene() const { return scene_; }
  /// The seabed in the world frame (nullptr for open water).
  const std::shared_ptr<const TriangleMesh>& seabed() const { return seabed_; }
  int seabedTileCount() const { return tile_count_; }
  /// How the seabed's distance is queried, chosen at build(): "height field of ..., by cell near the
  /// vehicle" when the seabed is a height field the backend indexes, else "whole mesh, N tiles (why)";
  /// "none (open water)" without a seabed. `validate` prints it.
  const std::string& seabedQuery() const { return seabed_query_; }
  const std::vector<ObstacleAsset>& obstacles() const { return obstacles_; }
  /// A fresh collision world for one user (an environment, a planner); query 0 is the AUV hull
  /// (capsule along body x), query 1 a sphere of the targets' radius plus margin.
  std::unique_ptr<CollisionWorld> makeCollisionWorld() const { return prototype_->clone(); }
  const std::shared_ptr<const BulletTerrain>& bulletTerrain() const { return terrain_; }
  /// Pose of the hull's collision shape in the body frame (capsules lie along z in collision shapes).
  const Iso3& X_BS() const { return X_BS_; }
  const CollisionShape& hullShape() const { return hull_; }
  /// Puts the moving obstacles of a world made by makeCollisionWorld() where they are at time t.
  void placeMovingObstacles(CollisionWorld& world, double t) const;

  static constexpr int kHullQuery = 0;
  static constexpr int kTargetQuery = 1;

 private:
  SceneConfig scene_;
  std::shared_ptr<const TriangleMesh> seabed_;
  int tile_count_ = 0;
  std::string seabed_query_ = "none (open water)";
  std::vector<ObstacleAsset> obstacles_;
  std::unique_ptr<CollisionWorld> prototype_;
  std::shared_ptr<const BulletTerrain> terrain_;
  CollisionShape hull_;
  Iso3 X_BS_ = Iso3::Identity();
};

/// What in a scene that loads is still likely a mistake, one sentence each (`validate` prints them as
/// warnings): an obstacle entirely outside the workspace, a fixed start pose of the AUV in collision,
/// below the seabed, outside the workspace, or inside a closed obstacle mesh (which a distance query
/// cannot see: mesh distances are unsigned).
std::vector<std::string> sceneWarnings(const SceneAssets& assets);

/// The shape of the AUV hull from its configuration, and its pose in the body frame.
CollisionShape hullCollisionShape(const AuvShapeConfig& shape, Iso3* X_BS);
/// Distance from the hull's centre to its farthest point along its length (a bound for predictions
/// and the planners' sphere).
double hullHalfLength(const AuvShapeConfig& shape);
/// Radius of the sphere swept along the hull's centre line in the continuous collision checks.
double hullSweptRadius(const AuvShapeConfig& shape);

}  // namespace auvlab

namespace auvlab {
/// Pose of an obstacle at time t (closed form, so every environment agrees without shared state):
/// drift moves at constant velocity and reflects at the workspace bounds; waypoints loop at constant
/// speed along the closed polyline.
Iso3 obstaclePoseAt(const ObstacleAsset& obstacle, double t, const WorkspaceConfig& workspace);
}  // namespace auvlab
