// The FCL collision backend. Meshes become BVHModel<OBBRSS>, primitives FCL shapes; static and moving
// objects live in two dynamic AABB tree managers so moving obstacles never force a static rebuild.
// A seabed offered as a height field is searched by cell (see seabedByCell()).

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/detail/gjk_solver_indep.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>

#include "auvlab/world/collision_world.h"
#include "auvlab/world/height_field.h"
#include "auvlab/world/surroundings_search.h"

namespace auvlab {
namespace {

using Geometry = fcl::CollisionGeometryd;
using Object = fcl::CollisionObjectd;
using Manager = fcl::DynamicAABBTreeCollisionManagerd;

std::shared_ptr<Geometry> makeGeometry(const CollisionShape& shape) {
  switch (shape.type) {
    case CollisionShape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
    case CollisionShape::Type::Box:
      return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
    case CollisionShape::Type::Capsule:
      return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
    case CollisionShape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case CollisionShape::Type::Mesh: {
      if (!shape.mesh || shape.mesh->triangles.empty()) throw std::invalid_argument("empty collision mesh");
      auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Vector3d> points(shape.mesh->vertices.begin(), shape.mesh->vertices.end());
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(shape.mesh->triangles.size());
      for (const auto& t : shape.mesh->triangles)
        triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                               static_cast<std::size_t>(t[2]));
      model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
      model->addSubModel(points, triangles);
      model->endModel();
      model->computeLocalAABB();
      return model;
    }
  }
  throw std::invalid_argument("unknown shape type");
}

void* idToUserData(int id) {
  // FCL's user data is a void*: the id is stored in it and read back, never dereferenced.
  return reinterpret_cast<void*>(static_cast<std::intptr_t>(id));  // NOLINT(performance-no-int-to-ptr)
}
int userDataToId(const Object* o) {
  return static_cast<int>(reinterpret_cast<std::intptr_t>(o->getUserData()));
}

struct CollideData {
  const Object* query = nullptr;
  bool hit = false;
};

bool collideCallback(Object* a, Object* b, void* data) {
  auto* d = static_cast<CollideData*>(data);
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(a, b, request, result);
  d->hit = result.isCollision();
  return d->hit;  // stop at the first contact
}

struct SeabedHitData {
  const Object* probe = nullptr;
  const std::vector<ObjectKind>* kinds = nullptr;
  bool hit = false;
};

bool seabedHitCallback(Object* a, Object* b, void* data) {
  auto* d = static_cast<SeabedHitData*>(data);
  const Object* other = (a == d->probe) ? b : a;
  if ((*d->kinds)[static_cast<std::size_t>(userDataToId(other))] != ObjectKind::Seabed) return false;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(a, b, request, result);
  d->hit = result.isCollision();
  return d->hit;
}

struct CandidateData {
  const Object* range_sphere = nullptr;
  std::vector<Object*> candidates;
};

bool candidateCallback(Object* a, Object* b, void* data) {
  auto* d = static_cast<CandidateData*>(data);
  d->candidates.push_back(a == d->range_sphere ? b : a);
  return false;  // collect every object whose box overlaps the sensing sphere's box
}

/// The request every exact distance runs with.
fcl::DistanceRequestd distanceRequest() {
  fcl::DistanceRequestd request(true);
  request.gjk_solver_type = fcl::GST_INDEP;  // FCL's own GJK: faster here than libccd's
  return request;
}

/// The proximity from FCL's result for the query and one object (found when the result names one).
Proximity proximityOf(const Object* query, const Object* other, ObjectKind kind,
                      const fcl::DistanceResultd& result) {
  Proximity p;
  if (result.o1 == nullptr && result.o2 == nullptr) return p;  // nothing nearer than the bound
  p.object = userDataToId(other);
  p.kind = kind;
  // Overlapping shapes report 0 or -1 depending on the pair; contact is inCollision()'s business.
  p.distance = std::max(0.0, result.min_distance);
  // FCL 0.7's nearest points are in the world frame and in argument order for shape pairs, but for a
  // mesh (BVH) against a shape the mesh's point always comes first, whatever the order, and against a
  // sphere both points are in the objects' own frames (found by probing; see FCL issues #171, #288 and
  // python-fcl #54). The collision suite pins each case down.
  if (other->getObjectType() == fcl::OT_BVH) {
    p.p_W_object = result.nearest_points[0];
    p.p_W_query = result.nearest_points[1];
    if (query->collisionGeometry()->getNodeType() == fcl::GEOM_SPHERE) {
      p.p_W_object = other->getTransform() * p.p_W_object;
      p.p_W_query = query->getTransform() * p.p_W_query;
    }
  } else {
    p.p_W_query = result.nearest_points[0];
    p.p_W_object = result.nearest_points[1];
  }
  return p;
}

/// Exact distance between the query and one object, or "nothing" (object = -1) when the object lies
/// farther than `upper_bound`. The bound prunes FCL's BVH traversal: we preset the result's minimum,
/// which fcl::distance() does not clear, so subtrees beyond it are never visited.
Proximity exactDistance(const Object* query, const Object* other, ObjectKind kind,
                        double upper_bound = std::numeric_limits<double>::max()) {
  fcl::DistanceResultd result;
  result.min_distance = upper_bound;
  fcl::distance(query, other, distanceRequest(), result);
  return proximityOf(query, other, kind, result);
}

/// A capsule holding a geometry, in its own frame: the points within `radius` of the segment a-b.
struct BoundingCapsule {
  Vec3 a_O = Vec3::Zero(), b_O = Vec3::Zero();
  double radius = 0.0;
  bool exact = false;  // the geometry is this capsule (a sphere or a capsule)
};

BoundingCapsule boundingCapsule(const Geometry& g) {
  if (g.getNodeType() == fcl::GEOM_SPHERE)
    return {Vec3::Zero(), Vec3::Zero(), static_cast<const fcl::Sphered&>(g).radius, true};
  if (g.getNodeType() == fcl::GEOM_CAPSULE) {
    const auto& c = static_cast<const fcl::Capsuled&>(g);
    return {Vec3(0, 0, -0.5 * c.lz), Vec3(0, 0, 0.5 * c.lz), c.radius, true};
  }
  if (g.getNodeType() == fcl::GEOM_CYLINDER) {
    const auto& c = static_cast<const fcl::Cylinderd&>(g);
    return {Vec3(0, 0, -0.5 * c.lz), Vec3(0, 0, 0.5 * c.lz), c.radius, false};
  }
  // The box's longest axis, with the half-diagonal of its cross-section as the radius.
  const Vec3 centre = 0.5 * (g.aabb_local.min_ + g.aabb_local.max_),
             half = 0.5 * (g.aabb_local.max_ - g.aabb_local.min_);
  Eigen::Index k = 0;
  half.maxCoeff(&k);
  Vec3 axis = Vec3::Zero();
  axis[k] = half[k];
  Vec3 cross = half;
  cross[k] = 0;
  return {centre - axis, centre + axis, cross.norm(), false};
}

/// A lower bound of the distance between two geometries held by capsules A and B (placed in the
/// world), kept below the rounding of its arithmetic.
double capsuleLowerBound(const BoundingCapsule& A, const Iso3& X_WA, const BoundingCapsule& B,
                         const Iso3& X_WB) {
  const double d =
      std::sqrt(segmentSegmentDistanceSq(X_WA * A.a_O, X_WA * A.b_O, X_WB * B.a_O, X_WB * B.b_O)) - A.radius -
      B.radius;
  return d - 1e-9 * (1.0 + std::abs(d));
}

/// The distance FCL's mesh-shape traversal computes for one triangle (its leaf test, with the solver
/// fcl::distance() builds for the request): the same call on the same numbers, so the same bits.
/// Returns the distance (-1 in contact) and the points on the query and on the triangle.
double triangleDistance(const Object* q, const HeightField::Triangle& t, const Iso3& X_WO,
                        const fcl::detail::GJKSolver_indep<double>& solver, Vec3* p_query, Vec3* p_object) {
  double d = 0;
  const Geometry* g = q->collisionGeometry().get();
  if (g->getNodeType() == fcl::GEOM_SPHERE)
    solver.shapeTriangleDistance(*static_cast<const fcl::Sphered*>(g), q->getTransform(), t.p_W[0], t.p_W[1],
                                 t.p_W[2], X_WO, &d, p_query, p_object);
  else
    solver.shapeTriangleDistance(*static_cast<const fcl::Capsuled*>(g), q->getTransform(), t.p_W[0], t.p_W[1],
                                 t.p_W[2], X_WO, &d, p_query, p_object);
  return d;
}

struct NearestData {
  const Object* query = nullptr;
  const std::vector<ObjectKind>* kinds = nullptr;
  Proximity best;
  bool skip_seabed = false;  // best holds the seabed's already
};

bool nearestCallback(Object* a, Object* b, void* data, double& min_dist) {
  auto* d = static_cast<NearestData*>(data);
  const Object* other = (a == d->query) ? b : a;
  const int id = userDataToId(other);
  const ObjectKind kind = (*d->kinds)[static_cast<std::size_t>(id)];
  if (d->skip_seabed && kind == ObjectKind::Seabed) {
    min_dist = d->best.distance;
    return min_dist <= 0.0;
  }
  Proximity p = exactDistance(d->query, other, kind, d->best.distance);
  if (p.found() && p.distance < d->best.distance) d->best = p;
  min_dist = d->best.distance;
  return min_dist <= 0.0;
}

class FclCollisionWorld final : public CollisionWorld {
 public:
  FclCollisionWorld()
      : static_manager_(std::make_unique<Manager>()), moving_manager_(std::make_unique<Manager>()) {}

  int addObject(const CollisionShape& shape, const Iso3& X_WO, ObjectKind kind, const std::string& name,
                bool moving) override {
    return addGeometry(makeGeometry(shape), X_WO, kind, name, moving);
  }

  void setPose(int id, const Iso3& X_WO) override {
    Entry& e = entries_.at(static_cast<std::size_t>(id));
    if (!e.moving) throw std::logic_error("setPose on static object '" + objectName(id) + "'");
    e.object->setTransform(X_WO);
    e.object->computeAABB();
    moving_dirty_ = true;
  }

  int addQuery(const CollisionShape& shape) override {
    queries_.push_back(std::make_unique<Object>(makeGeometry(shape)));
    return static_cast<int>(queries_.size()) - 1;
  }

  void update() override {
    if (static_dirty_) {
      static_manager_->setup();
      static_dirty_ = false;
    }
    if (moving_dirty_) {
      moving_manager_->update();
      moving_dirty_ = false;
    }
  }

  bool inCollision(int query, const Iso3& X_WQ) const override {
    Object* q = placeQuery(query, X_WQ);
    CollideData data{q, false};
    static_manager_->collide(q, &data, collideCallback);
    if (!data.hit) moving_manager_->collide(q, &data, collideCallback);
    return data.hit;
  }

  bool sweptSphereInCollision(const Vec3& a_W, const Vec3& b_W, double radius) const override {
    const Vec3 d = b_W - a_W;
    const double length = d.norm();
    Iso3 X = Iso3::Identity();
    X.translation() = 0.5 * (a_W + b_W);
    if (length > 1e-12) X.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), d / length).toRotationMatrix();
    Object swept(std::make_shared<fcl::Capsuled>(radius, length), X);
    swept.computeAABB();
    CollideData data{&swept, false};
    static_manager_->collide(&swept, &data, collideCallback);
    if (!data.hit) moving_manager_->collide(&swept, &data, collideCallback);
    return data.hit;
  }

  bool underSeabed(const Vec3& p_W, double top_z) const override {
    if (p_W.z() >= top_z) return false;
    const double length = top_z - p_W.z();
    Iso3 X = Iso3::Identity();
    X.translation() = p_W + Vec3(0, 0, 0.5 * length);
    Object probe(std::make_shared<fcl::Capsuled>(1e-3, length), X);
    probe.computeAABB();
    SeabedHitData data{&probe, &kinds_, false};
    static_manager_->collide(&probe, &data, seabedHitCallback);
    return data.hit;
  }

  Proximity nearest(int query, const Iso3& X_WQ) const override {
    Object* q = placeQuery(query, X_WQ);
    NearestData data{q, &kinds_, {}, false};
    // The seabed by cell when its triangles decide it; then the obstacles, bounded by it.
    const BoundingCapsule held = boundingCapsule(*q->collisionGeometry());
    double tie = 0;
    if (field_ && held.exact)
      data.skip_seabed = seabedByCell(q, held, std::numeric_limits<double>::max(), &data.best, &tie);
    static_manager_->distance(q, &data, nearestCallback);
    moving_manager_->distance(q, &data, nearestCallback);
    return data.best;
  }

  bool useSeabedHeightField(std::shared_ptr<const HeightField> field) override {
    field_ = std::move(field);
    return true;
  }

  Surroundings surroundings(int query, const Iso3& X_WQ, double range, int max_obstacles) const override {
    Object* q = placeQuery(query, X_WQ);
    // Broadphase range query: every object whose box overlaps the box of a sphere of radius
    // (range + the query shape's own extent) around the query.
    const fcl::AABBd& qbox = q->getAABB();
    const double reach = range + 0.5 * (qbox.max_ - qbox.min_).norm();
    if (!range_sphere_ || range_radius_ != reach) {
      range_sphere_ = std::make_unique<Object>(std::make_shared<fcl::Sphered>(reach));
      range_radius_ = reach;
    }
    range_sphere_->setTransform(Iso3(Eigen::Translation3d(X_WQ.translation())));
    range_sphere_->computeAABB();
    CandidateData data{range_sphere_.get(), {}};
    data.candidates.reserve(64);
    static_manager_->collide(range_sphere_.get(), &data, candidateCallback);
    moving_manager_->collide(range_sphere_.get(), &data, candidateCallback);

    const BoundingCapsule held = boundingCapsule(*q->collisionGeometry());
    const bool by_cell = field_ && held.exact;
    std::vector<SurroundingsCandidate> candidates;
    candidates.reserve(data.candidates.size());
    for (Object* o : data.candidates) {
      const int id = userDataToId(o);
      const ObjectKind kind = kinds_[static_cast<std::size_t>(id)];
      if (by_cell && kind == ObjectKind::Seabed) continue;
      const Entry& e = entries_[static_cast<std::size_t>(id)];
      const double skip =
          kind == ObjectKind::Obstacle ? capsuleLowerBound(held, X_WQ, e.held, o->getTransform()) : 0.0;
      candidates.push_back({qbox.distance(o->getAABB()), id, kind, skip});
    }
    Surroundings out = searchSurroundings(std::move(candidates), range, max_obstacles, exactIn(q));
    if (by_cell) {
      out.seabed = seabedWithin(q, held, range);
      ++out.candidates_tested;
    }
    return out;
  }

  std::unique_ptr<CollisionWorld> clone() const override {
    auto copy = std::make_unique<FclCollisionWorld>();
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      const Entry& e = entries_[i];
      copy->addGeometry(e.geometry, e.object->getTransform(), kinds_[i], objectName(static_cast<int>(i)),
                        e.moving);
    }
    for (const auto& q : queries_)
      copy->queries_.push_back(
          std::make_unique<Object>(std::const_pointer_cast<Geometry>(q->collisionGeometry())));
    copy->field_ = field_;
    copy->update();
    return copy;
  }

  std::string backendName() const override { return "fcl"; }

 private:
  struct Entry {
    std::shared_ptr<Geometry> geometry;  // immutable after construction, shared between clones
    std::unique_ptr<Object> object;
    bool moving = false;
    BoundingCapsule held;  // holds the geometry, in its frame
  };

  int addGeometry(std::shared_ptr<Geometry> geometry, const Iso3& X_WO, ObjectKind kind,
                  const std::string& name, bool moving) {
    const int id = registerObject(name, kind);
    kinds_.push_back(kind);
    Entry e{std::move(geometry), nullptr, moving, {}};
    e.object = std::make_unique<Object>(e.geometry, X_WO);
    e.held = boundingCapsule(*e.geometry);  // after the object computed the geometry's local box
    e.object->setUserData(idToUserData(id));
    e.object->computeAABB();
    if (moving) {
      moving_manager_->registerObject(e.object.get());
      moving_dirty_ = true;
    } else {
      static_manager_->registerObject(e.object.get());
      static_dirty_ = true;
    }
    entries_.push_back(std::move(e));
    return id;
  }

  std::function<Proximity(int, double)> exactIn(const Object* q) const {
    return [this, q](int id, double limit) {
      return exactDistance(q, entries_[static_cast<std::size_t>(id)].object.get(),
                           kinds_[static_cast<std::size_t>(id)], limit);
    };
  }

  /// The seabed nearer than `limit` from the objects themselves (FCL on each seabed object by the
  /// distance of its box, as surroundings() does without a field), among `only` when given.
  Proximity seabedFromObjects(const Object* q, double limit, const std::vector<int>* only = nullptr) const {
    std::vector<SurroundingsCandidate> candidates;
    for (std::size_t id = 0; id < entries_.size(); ++id) {
      const int object = static_cast<int>(id);
      if (kinds_[id] != ObjectKind::Seabed) continue;
      if (only && std::find(only->begin(), only->end(), object) == only->end()) continue;
      candidates.push_back(
          {q->getAABB().distance(entries_[id].object->getAABB()), object, ObjectKind::Seabed});
    }
    return searchSurroundings(std::move(candidates), limit, 0, exactIn(q)).seabed;
  }

  /// The seabed nearer than `limit` from the triangles of the cells near the query: FCL's own triangle
  /// test on every triangle the field cannot rule out, the nearest kept. The result is FCL's on the
  /// whole seabed: the same triangle, so the same bits. Returns false when the triangles do not decide
  /// it: in contact, when the field's bound did not hold, or when two triangles at exactly the same
  /// distance report different points or objects (FCL keeps the one its tree visits first); `*tie` is
  /// then that distance (NaN otherwise) and field_candidates_ hold the triangles.
  bool seabedByCell(const Object* q, const BoundingCapsule& held, double limit, Proximity* out,
                    double* tie) const {
    const Iso3& X_WQ = q->getTransform();
    const double bound = field_->nearCapsule(X_WQ * held.a_O, X_WQ * held.b_O, held.radius, limit,
                                             kFieldSlack, &field_candidates_);
    fcl::detail::GJKSolver_indep<double> solver;
    solver.gjk_tolerance = distanceRequest().distance_tolerance;  // as fcl::distance() sets it
    fcl::DistanceResultd result;
    result.min_distance = limit;
    int best = -1;
    bool tied = false;
    for (const HeightFieldCandidate& c : field_candidates_) {
      if (c.lower_bound > result.min_distance) break;
      const HeightField::Triangle& t = field_->triangle(c.triangle);
      Vec3 p_query, p_object;
      const double d =
          triangleDistance(q, t, entries_[static_cast<std::size_t>(t.object)].object->getTransform(), solver,
                           &p_query, &p_object);
      if (d < result.min_distance) {
        result.min_distance = d;
        result.nearest_points[0] = p_object;  // mesh first, as FCL's mesh-shape traversal stores them
        result.nearest_points[1] = p_query;
        best = c.triangle;
        tied = false;
      } else if (d == result.min_distance && best >= 0) {
        // Which of the two FCL keeps matters only when they differ in what it reports.
        tied = tied || t.object != field_->triangle(best).object || p_object != result.nearest_points[0] ||
               p_query != result.nearest_points[1];
      }
    }
    *tie = std::numeric_limits<double>::quiet_NaN();
    *out = {};
    if (best < 0 && bound >= limit) return true;  // nothing nearer than the limit
    if (best < 0 || result.min_distance <= 0 || result.min_distance >= bound) return false;
    if (tied) {
      *tie = result.min_distance;
      return false;
    }
    const Object* object = entries_[static_cast<std::size_t>(field_->triangle(best).object)].object.get();
    result.o1 = object->collisionGeometry().get();
    result.o2 = q->collisionGeometry().get();
    *out = proximityOf(q, object, ObjectKind::Seabed, result);
    return true;
  }

  /// The seabed part of surroundings(): by cell, and where the triangles do not decide, FCL on the
  /// seabed objects in the order surroundings() visits them (a tie: bounded just above its distance).
  Proximity seabedWithin(const Object* q, const BoundingCapsule& held, double limit) const {
    Proximity p;
    double tie = 0;
    if (seabedByCell(q, held, limit, &p, &tie)) return p;
    if (!std::isnan(tie)) {
      std::vector<int> objects;
      for (const HeightFieldCandidate& c : field_candidates_)
        objects.push_back(field_->triangle(c.triangle).object);
      p = seabedFromObjects(q, std::nextafter(tie, limit), &objects);
      if (p.found()) return p;
    }
    return seabedFromObjects(q, limit);
  }

  Object* placeQuery(int query, const Iso3& X_WQ) const {
    Object* q = queries_.at(static_cast<std::size_t>(query)).get();
    q->setTransform(X_WQ);
    q->computeAABB();
    return q;
  }

  std::vector<Entry> entries_;
  std::vector<ObjectKind> kinds_;
  std::vector<std::unique_ptr<Object>> queries_;
  mutable std::unique_ptr<Object> range_sphere_;
  std::shared_ptr<const HeightField> field_;  // the seabed by cell, when it is a height field
  mutable std::vector<HeightFieldCandidate> field_candidates_;
  static constexpr double kFieldSlack = 1e-4;  // relative; far above GJK's error (tolerance 1e-6)
  mutable double range_radius_ = -1.0;
  std::unique_ptr<Manager> static_manager_;
  std::unique_ptr<Manager> moving_manager_;
  bool static_dirty_ = false;
  bool moving_dirty_ = false;
};

}  // namespace

std::unique_ptr<CollisionWorld> makeFclCollisionWorld() {
  return std::make_unique<FclCollisionWorld>();
}

}  // namespace auvlab
