// The FCL collision backend. Meshes become BVHModel<OBBRSS>, primitives FCL shapes; static and moving
// objects live in two dynamic AABB tree managers so moving obstacles never force a static rebuild.

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "auvlab/world/collision_world.h"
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

/// Exact distance between the query and one object, or "nothing" (object = -1) when the object lies
/// farther than `upper_bound`. The bound prunes FCL's BVH traversal: we preset the result's minimum,
/// which fcl::distance() does not clear, so subtrees beyond it are never visited.
Proximity exactDistance(const Object* query, const Object* other, ObjectKind kind,
                        double upper_bound = std::numeric_limits<double>::max()) {
  fcl::DistanceRequestd request(true);
  request.gjk_solver_type = fcl::GST_INDEP;  // FCL's own GJK: faster here than libccd's
  fcl::DistanceResultd result;
  result.min_distance = upper_bound;
  fcl::distance(query, other, request, result);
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

struct NearestData {
  const Object* query = nullptr;
  const std::vector<ObjectKind>* kinds = nullptr;
  Proximity best;
};

bool nearestCallback(Object* a, Object* b, void* data, double& min_dist) {
  auto* d = static_cast<NearestData*>(data);
  const Object* other = (a == d->query) ? b : a;
  const int id = userDataToId(other);
  Proximity p = exactDistance(d->query, other, (*d->kinds)[static_cast<std::size_t>(id)], d->best.distance);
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
    NearestData data{q, &kinds_, {}};
    static_manager_->distance(q, &data, nearestCallback);
    moving_manager_->distance(q, &data, nearestCallback);
    return data.best;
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

    std::vector<SurroundingsCandidate> candidates;
    candidates.reserve(data.candidates.size());
    for (Object* o : data.candidates) {
      const int id = userDataToId(o);
      candidates.push_back({qbox.distance(o->getAABB()), id, kinds_[static_cast<std::size_t>(id)]});
    }
    return searchSurroundings(std::move(candidates), range, max_obstacles, [&](int id, double limit) {
      return exactDistance(q, entries_[static_cast<std::size_t>(id)].object.get(),
                           kinds_[static_cast<std::size_t>(id)], limit);
    });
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
    copy->update();
    return copy;
  }

  std::string backendName() const override { return "fcl"; }

 private:
  struct Entry {
    std::shared_ptr<Geometry> geometry;  // immutable after construction, shared between clones
    std::unique_ptr<Object> object;
    bool moving = false;
  };

  int addGeometry(std::shared_ptr<Geometry> geometry, const Iso3& X_WO, ObjectKind kind,
                  const std::string& name, bool moving) {
    const int id = registerObject(name, kind);
    kinds_.push_back(kind);
    Entry e{std::move(geometry), nullptr, moving};
    e.object = std::make_unique<Object>(e.geometry, X_WO);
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
