#pragma once
// The collision role: one interface, several backends (FCL is the reference; others cross-check it).
// A CollisionWorld holds the scene's static geometry (seabed tiles, fixed obstacles) and moving
// obstacles, and answers queries for registered query shapes (the vehicle, a planner's inflated sphere).
//
// Distances are exact and unsigned outside contact; whether shapes touch is decided by inCollision()
// (FCL reports unsigned or -1 distances for overlapping meshes, see docs/dependencies.md).
//
// Thread safety: queries are const but reuse per-instance query objects, so one instance serves one
// thread at a time. clone() makes an independent instance that shares the immutable geometry.

#include <memory>
#include <string>
#include <vector>

#include "auvlab/common/math.h"
#include "auvlab/world/mesh.h"

namespace auvlab {

class HeightField;

/// A collision shape in its own frame S. Capsules and cylinders have their axis along local z.
struct CollisionShape {
  enum class Type { Sphere, Box, Capsule, Cylinder, Mesh };
  Type type = Type::Sphere;
  double radius = 0.5;
  double length = 1.0;       // capsule: length of the segment between the two hemisphere centres
  Vec3 size = Vec3::Ones();  // box edges
  std::shared_ptr<const TriangleMesh> mesh;

  static CollisionShape sphere(double r) { return {Type::Sphere, r, 0, Vec3::Zero(), nullptr}; }
  static CollisionShape box(const Vec3& edges) { return {Type::Box, 0, 0, edges, nullptr}; }
  static CollisionShape capsule(double r, double segment) {
    return {Type::Capsule, r, segment, Vec3::Zero(), nullptr};
  }
  static CollisionShape cylinder(double r, double len) {
    return {Type::Cylinder, r, len, Vec3::Zero(), nullptr};
  }
  static CollisionShape triangles(std::shared_ptr<const TriangleMesh> m) {
    return {Type::Mesh, 0, 0, Vec3::Zero(), std::move(m)};
  }
};

enum class ObjectKind { Seabed, Obstacle };

/// The nearest point pair between a query shape and one object.
struct Proximity {
  int object = -1;  // object id; -1 where nothing lies within range
  ObjectKind kind = ObjectKind::Obstacle;
  double distance = std::numeric_limits<double>::infinity();
  Vec3 p_W_object = Vec3::Zero();  // nearest point on the object
  Vec3 p_W_query = Vec3::Zero();   // nearest point on the query shape
  bool found() const { return object >= 0; }
};

/// What the vehicle senses within a range: the seabed and the nearest obstacles, nearest first.
struct Surroundings {
  Proximity seabed;
  std::vector<Proximity> obstacles;  // at most the number asked for, ascending distance
  int candidates_tested = 0;         // exact distance queries run (for benchmarks)
  /// Smallest distance to anything within range (infinity when nothing is).
  double clearance() const {
    double d = seabed.distance;
    for (const auto& o : obstacles) d = std::min(d, o.distance);
    return d;
  }
};

class CollisionWorld {
 public:
  virtual ~CollisionWorld() = default;

  /// Adds an object at pose X_WO; `moving` objects may later change pose with setPose().
  virtual int addObject(const CollisionShape& shape, const Iso3& X_WO, ObjectKind kind,
                        const std::string& name, bool moving) = 0;
  virtual void setPose(int object, const Iso3& X_WO) = 0;
  /// Registers a query shape; returns its handle.
  virtual int addQuery(const CollisionShape& shape) = 0;
  /// Builds acceleration structures after the last addObject()/setPose() batch.
  virtual void update() = 0;
  /// Offers the seabed objects' triangles indexed as a height field. A backend that takes it answers
  /// the seabed part of surroundings() for sphere and capsule queries from the cells near the query,
  /// with the same result as from the seabed objects; returns whether it does (the default: no).
  virtual bool useSeabedHeightField(std::shared_ptr<const HeightField> field) {
    (void)field;
    return false;
  }

  /// True when the query shape at X_WQ touches or penetrates any object.
  virtual bool inCollision(int query, const Iso3& X_WQ) const = 0;
  /// True when a sphere of `radius` swept from a to b (a capsule) touches anything: the continuous check
  /// that catches a hull tunnelling through a thin obstacle or the seabed within one step.
  virtual bool sweptSphereInCollision(const Vec3& a_W, const Vec3& b_W, double radius) const = 0;
  /// True when p_W lies beneath the seabed: the vertical segment from p_W up to top_z crosses a seabed
  /// object. (Collision and mesh distances cannot tell: a point fully under a surface touches nothing.)
  virtual bool underSeabed(const Vec3& p_W, double top_z) const = 0;
  /// The nearest object overall (no range limit).
  virtual Proximity nearest(int query, const Iso3& X_WQ) const = 0;
  /// The seabed and up to `max_obstacles` nearest obstacles within `range` metres.
  virtual Surroundings surroundings(int query, const Iso3& X_WQ, double range, int max_obstacles) const = 0;

  virtual std::unique_ptr<CollisionWorld> clone() const = 0;
  virtual std::string backendName() const = 0;

  const std::string& objectName(int id) const { return names_.at(static_cast<std::size_t>(id)); }
  ObjectKind objectKind(int id) const { return kinds_.at(static_cast<std::size_t>(id)); }

 protected:
  int registerObject(const std::string& name, ObjectKind kind) {
    names_.push_back(name);
    kinds_.push_back(kind);
    return static_cast<int>(names_.size()) - 1;
  }

 private:
  std::vector<std::string> names_;
  std::vector<ObjectKind> kinds_;
};

/// The FCL backend (BVHModel<OBBRSS> meshes, dynamic AABB tree broadphase, static and moving apart).
std::unique_ptr<CollisionWorld> makeFclCollisionWorld();

}  // namespace auvlab
