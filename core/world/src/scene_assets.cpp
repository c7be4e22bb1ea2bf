#include "auvlab/world/scene_assets.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "auvlab/common/error.h"
#include "auvlab/world/height_field.h"

namespace auvlab {

CollisionShape hullCollisionShape(const AuvShapeConfig& shape, Iso3* X_BS) {
  *X_BS = Iso3::Identity();
  if (shape.type == HullShape::Capsule) {
    // Collision capsules lie along their local z; the hull lies along body x.
    X_BS->linear() = Eigen::AngleAxisd(kPi / 2, Vec3::UnitY()).toRotationMatrix();
    return CollisionShape::capsule(shape.radius_m, shape.length_m - 2 * shape.radius_m);
  }
  return CollisionShape::box(shape.size);
}

double hullHalfLength(const AuvShapeConfig& shape) {
  return shape.type == HullShape::Capsule ? 0.5 * shape.length_m : 0.5 * shape.size.norm();
}

double hullSweptRadius(const AuvShapeConfig& shape) {
  return shape.type == HullShape::Capsule ? shape.radius_m : 0.5 * shape.size.minCoeff();
}

void SceneAssets::placeMovingObstacles(CollisionWorld& world, double t) const {
  bool moved = false;
  for (const auto& o : obstacles_) {
    if (o.motion.type == ObstacleMotionType::Static) continue;
    world.setPose(o.object_id, obstaclePoseAt(o, t, scene_.workspace));
    moved = true;
  }
  if (moved) world.update();
}

namespace {
/// loadMesh, with an error that starts at the scene entry naming the mesh.
TriangleMesh loadSceneMesh(const std::string& file, const Vec3& scale, const SourceLocation& named_at) {
  try {
    return loadMesh(file, scale);
  } catch (const ConfigError& e) {
    if (named_at.file.empty()) throw;
    throw ConfigError(named_at, "mesh " + file + ": " + e.message());
  }
}

/// Offers the seabed to the world as a height field when it is one; says which query was chosen.
std::string chooseSeabedQuery(const TriangleMesh& seabed_W, const std::vector<int>& tile_of,
                              const std::vector<int>& tile_ids, CollisionWorld& world) {
  std::vector<int> object_of;
  object_of.reserve(tile_of.size());
  for (const int tile : tile_of) object_of.push_back(tile_ids[static_cast<std::size_t>(tile)]);
  std::string why_not;
  auto field = HeightField::detect(seabed_W, object_of, &why_not);
  const std::string tiles = std::to_string(tile_ids.size()) + " tiles";
  if (!field) return "whole mesh, " + tiles + " (not a height field: " + why_not + ")";
  const std::string grid = field->describe();
  if (!world.useSeabedHeightField(std::move(field)))
    return "whole mesh, " + tiles + " (a height field of " + grid + ", which the " + world.backendName() +
           " backend does not index)";
  return "height field of " + grid + ", by cell near the vehicle";
}
}  // namespace

std::shared_ptr<const SceneAssets> SceneAssets::build(const SceneConfig& scene,
                                                      const CollisionWorldFactory& factory) {
  auto assets = std::shared_ptr<SceneAssets>(new SceneAssets());
  assets->scene_ = scene;
  assets->prototype_ = factory();
  CollisionWorld& world = *assets->prototype_;

  if (!scene.seabed.mesh.empty()) {
    const Iso3 X_WS = makePose(scene.seabed.pose.position, rotationFromRpyDeg(scene.seabed.pose.rpy_deg));
    auto mesh = std::make_shared<TriangleMesh>(
        transformMesh(loadSceneMesh(scene.seabed.mesh, scene.seabed.scale, scene.seabed.mesh_at), X_WS));
    std::vector<int> tile_of;
    const auto tiles = tileMesh(*mesh, scene.seabed.tile_size_m, &tile_of);
    std::vector<int> tile_ids;
    for (std::size_t i = 0; i < tiles.size(); ++i)
      tile_ids.push_back(
          world.addObject(CollisionShape::triangles(std::make_shared<const TriangleMesh>(tiles[i])),
                          Iso3::Identity(), ObjectKind::Seabed, "seabed/" + std::to_string(i), false));
    assets->tile_count_ = static_cast<int>(tiles.size());
    assets->seabed_query_ = chooseSeabedQuery(*mesh, tile_of, tile_ids, world);
    assets->terrain_ = makeBulletTerrain(mesh);
    assets->seabed_ = mesh;
  }

  std::map<std::string, std::shared_ptr<const TriangleMesh>> mesh_cache;  // rocks share mesh files
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const ObstacleConfig& c = scene.obstacles[i];
    ObstacleAsset a;
    a.name = c.name.empty() ? "obstacle/" + std::to_string(i) : c.name;
    a.X_WO = makePose(c.pose.position, rotationFromRpyDeg(c.pose.rpy_deg));
    a.motion = c.motion;
    if (c.type == ObstacleType::Mesh) {
      const std::string key = c.mesh + "|" + std::to_string(c.scale.x()) + "," + std::to_string(c.scale.y()) +
                              "," + std::to_string(c.scale.z());
      auto& cached = mesh_cache[key];
      if (!cached) cached = std::make_shared<const TriangleMesh>(loadSceneMesh(c.mesh, c.scale, c.mesh_at));
      a.shape = CollisionShape::triangles(cached);
    } else if (c.type == ObstacleType::Box) {
      a.shape = CollisionShape::box(c.size);
    } else if (c.type == ObstacleType::Sphere) {
      a.shape = CollisionShape::sphere(c.radius_m);
    } else {
      a.shape = CollisionShape::cylinder(c.radius_m, c.length_m);
    }
    a.object_id = world.addObject(a.shape, a.X_WO, ObjectKind::Obstacle, a.name,
                                  c.motion.type != ObstacleMotionType::Static);
    assets->obstacles_.push_back(std::move(a));
  }

  assets->hull_ = hullCollisionShape(scene.auv.shape, &assets->X_BS_);
  world.addQuery(assets->hull_);
  world.addQuery(CollisionShape::sphere(scene.targets.radius_m + scene.targets.clearance_margin_m));
  world.update();
  spdlog::debug("scene '{}': {} seabed tiles, {} obstacles, current {}", scene.name, assets->tile_count_,
                assets->obstacles_.size(), scene.current.enabled ? "on" : "off");
  return assets;
}

namespace {
bool insideBox(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

/// The world-frame bounds of an obstacle at its initial pose (of its vertices for a mesh, of a sphere
/// around it for a primitive).
Aabb obstacleBounds(const ObstacleAsset& o) {
  if (o.shape.mesh) return transformMesh(*o.shape.mesh, o.X_WO).bounds();
  const double r = std::max({o.shape.radius, 0.5 * o.shape.size.norm(), 0.5 * o.shape.length});
  const Vec3 c = o.X_WO.translation();
  return Aabb{c - Vec3::Constant(r), c + Vec3::Constant(r)};
}

std::string formatPoint(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p.x(), p.y(), p.z());
  return buf;
}

void startPoseWarnings(const SceneAssets& assets, std::vector<std::string>& out) {
  const SceneConfig& s = assets.scene();
  const Vec3& p_W = s.auv.start.position;
  const std::string where = "auv.start.position " + formatPoint(p_W);
  if (!insideBox(p_W, s.workspace.min, s.workspace.max)) out.push_back(where + " is outside the workspace");
  const auto world = assets.makeCollisionWorld();
  const Iso3 X_WB =
      makePose(p_W, rotationFromYawPitch(s.auv.start.yaw_deg * kDegToRad, s.auv.start.pitch_deg * kDegToRad));
  if (world->inCollision(SceneAssets::kHullQuery, X_WB * assets.X_BS()))
    out.push_back(where + ": the hull is in collision there (every episode ends at its first step)");
  if (world->underSeabed(p_W, s.workspace.max.z())) out.push_back(where + " is below the seabed");
  for (const auto& o : assets.obstacles())
    if (o.shape.mesh && pointInsideClosedMesh(*o.shape.mesh, o.X_WO.inverse() * p_W))
      out.push_back(where + " is inside obstacle '" + o.name + "' (a closed mesh)");
}
}  // namespace

std::vector<std::string> sceneWarnings(const SceneAssets& assets) {
  const SceneConfig& s = assets.scene();
  std::vector<std::string> out;
  const Aabb workspace{s.workspace.min, s.workspace.max};
  for (const auto& o : assets.obstacles())
    if (obstacleBounds(o).distance(workspace) > 0)
      out.push_back("obstacle '" + o.name + "' at " + formatPoint(o.X_WO.translation()) +
                    " lies entirely outside the workspace (nothing can meet it)");
  if (!s.auv.start.sample) startPoseWarnings(assets, out);
  return out;
}

}  // namespace auvlab

namespace auvlab {
namespace {
/// Position on [lo, hi] of a point starting at x moving at v for t seconds with reflections.
double reflect(double x, double v, double t, double lo, double hi) {
  const double span = hi - lo;
  if (span <= 0) return x;
  double s = std::fmod(x - lo + v * t, 2 * span);
  if (s < 0) s += 2 * span;
  return lo + (s <= span ? s : 2 * span - s);
}
}  // namespace

Iso3 obstaclePoseAt(const ObstacleAsset& o, double t, const WorkspaceConfig& ws) {
  Iso3 X = o.X_WO;
  if (o.motion.type == ObstacleMotionType::Drift) {
    for (int k = 0; k < 3; ++k)
      X.translation()[k] =
          reflect(o.X_WO.translation()[k], o.motion.velocity_mps[k], t, ws.min[k], ws.max[k]);
  } else if (o.motion.type == ObstacleMotionType::Waypoints) {
    const auto& w = o.motion.waypoints;
    double loop = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) loop += (w[(i + 1) % w.size()] - w[i]).norm();
    if (loop <= 0) return X;
    double s = std::fmod(o.motion.speed_mps * t, loop);
    for (std::size_t i = 0; i < w.size(); ++i) {
      const Vec3 leg = w[(i + 1) % w.size()] - w[i];
      if (s <= leg.norm()) {
        X.translation() = leg.norm() > 0 ? Vec3(w[i] + leg.normalized() * s) : w[i];
        break;
      }
      s -= leg.norm();
    }
  }
  return X;
}
}  // namespace auvlab
