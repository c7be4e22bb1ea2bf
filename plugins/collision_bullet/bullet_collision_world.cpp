// The Bullet collision backend (alias "bullet"): btCollisionWorld with a dynamic AABB tree broadphase.
// Collision is Bullet's contact test (contact distance <= 0); distances are Bullet's GJK
// (btGjkPairDetector with EPA for penetration) between convex shapes, and between the query and each
// triangle of a mesh that lies within the distance bound (btBvhTriangleMeshShape::processAllTriangles).
// Shape margins are zero, so boxes, cylinders and triangles are exact. It is slower than FCL on large
// meshes and serves as an independent cross-check: the collision suite runs against both.
//
// Thread safety: as CollisionWorld; clone() shares the immutable shapes.

#include <BulletCollision/CollisionShapes/btTriangleShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <btBulletCollisionCommon.h>

#include <limits>

#include "auvlab/plugin_api/registry.h"
#include "auvlab/world/bullet_conversions.h"
#include "auvlab/world/surroundings_search.h"

namespace auvlab {
namespace {
using bullet::fromBt;
using bullet::toBt;

/// A shape and what keeps its data alive (meshes reference their vertex arrays).
struct ShapeHolder {
  std::shared_ptr<const TriangleMesh> mesh;
  std::vector<int> indices;
  std::vector<btScalar> vertices;
  std::unique_ptr<btTriangleIndexVertexArray> array;
  std::unique_ptr<btCollisionShape> shape;
  bool convex() const { return shape->isConvex(); }
};

std::shared_ptr<ShapeHolder> makeShape(const CollisionShape& s) {
  auto h = std::make_shared<ShapeHolder>();
  switch (s.type) {
    case CollisionShape::Type::Sphere:
      h->shape = std::make_unique<btSphereShape>(s.radius);
      break;
    case CollisionShape::Type::Box:
      h->shape = std::make_unique<btBoxShape>(toBt(s.size / 2));
      break;
    case CollisionShape::Type::Capsule:
      h->shape = std::make_unique<btCapsuleShapeZ>(s.radius, s.length);
      break;
    case CollisionShape::Type::Cylinder:
      h->shape = std::make_unique<btCylinderShapeZ>(btVector3(s.radius, s.radius, s.length / 2));
      break;
    case CollisionShape::Type::Mesh: {
      h->mesh = s.mesh;
      for (const auto& t : s.mesh->triangles)
        for (int k = 0; k < 3; ++k) h->indices.push_back(t[k]);
      for (const auto& v : s.mesh->vertices)
        for (int k = 0; k < 3; ++k) h->vertices.push_back(v[k]);
      h->array = std::make_unique<btTriangleIndexVertexArray>(
          static_cast<int>(s.mesh->triangles.size()), h->indices.data(), 3 * static_cast<int>(sizeof(int)),
          static_cast<int>(s.mesh->vertices.size()), h->vertices.data(),
          3 * static_cast<int>(sizeof(btScalar)));
      h->shape = std::make_unique<btBvhTriangleMeshShape>(h->array.get(), true);
      break;
    }
  }
  // Zero margins: Bullet's default 4 cm would round boxes and cylinders and push triangles outward.
  // Spheres and capsules keep their radius as their (implicit) margin.
  if (s.type == CollisionShape::Type::Box || s.type == CollisionShape::Type::Cylinder ||
      s.type == CollisionShape::Type::Mesh)
    h->shape->setMargin(0.0);
  return h;
}

/// GJK distance between two convex shapes; negative when they overlap (EPA depth).
Proximity convexDistance(const btConvexShape* a, const btTransform& Xa, const btConvexShape* b,
                         const btTransform& Xb) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(a, b, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = Xa;
  input.m_transformB = Xb;
  btPointCollector out;
  gjk.getClosestPoints(input, out, nullptr);
  Proximity p;
  if (!out.m_hasResult) return p;
  p.distance = out.m_distance;
  p.p_W_object = fromBt(out.m_pointInWorld);                                           // on b
  p.p_W_query = fromBt(out.m_pointInWorld + out.m_normalOnBInWorld * out.m_distance);  // on a
  p.object = 0;
  return p;
}

struct ContactCallback : btCollisionWorld::ContactResultCallback {
  const std::vector<ObjectKind>* kinds = nullptr;
  bool seabed_only = false;
  bool hit = false;
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    if (!btCollisionWorld::ContactResultCallback::needsCollision(proxy)) return false;
    if (!seabed_only) return true;
    const auto* o = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    return o->getUserIndex() >= 0 &&
           (*kinds)[static_cast<std::size_t>(o->getUserIndex())] == ObjectKind::Seabed;
  }
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    if (cp.getDistance() <= 0) hit = true;
    return 0;
  }
};

class BulletCollisionWorld final : public CollisionWorld {
 public:
  BulletCollisionWorld()
      : dispatcher_(&configuration_), world_(&dispatcher_, &broadphase_, &configuration_) {}

  ~BulletCollisionWorld() override {
    for (auto& e : entries_) world_.removeCollisionObject(e.object.get());
  }

  int addObject(const CollisionShape& shape, const Iso3& X_WO, ObjectKind kind, const std::string& name,
                bool moving) override {
    return addHolder(makeShape(shape), X_WO, kind, name, moving);
  }

  void setPose(int id, const Iso3& X_WO) override {
    Entry& e = entries_.at(static_cast<std::size_t>(id));
    e.object->setWorldTransform(toBt(X_WO));
    world_.updateSingleAabb(e.object.get());
  }

  int addQuery(const CollisionShape& shape) override {
    auto h = makeShape(shape);
    if (!h->convex()) throw std::invalid_argument("bullet backend: query shapes must be convex");
    queries_.push_back(std::move(h));
    return static_cast<int>(queries_.size()) - 1;
  }

  void update() override { world_.updateAabbs(); }

  bool inCollision(int query, const Iso3& X_WQ) const override {
    return contact(queries_.at(static_cast<std::size_t>(query))->shape.get(), toBt(X_WQ), false);
  }

  bool sweptSphereInCollision(const Vec3& a, const Vec3& b, double radius) const override {
    const Vec3 d = b - a;
    btCapsuleShapeZ capsule(radius, d.norm());
    Iso3 X = Iso3::Identity();
    X.translation() = 0.5 * (a + b);
    if (d.norm() > 1e-12) X.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), d.normalized()).toRotationMatrix();
    return contact(&capsule, toBt(X), false);
  }

  bool underSeabed(const Vec3& p, double top_z) const override {
    if (p.z() >= top_z) return false;
    btCapsuleShapeZ probe(1e-3, top_z - p.z());
    return contact(
        &probe, btTransform(btQuaternion::getIdentity(), toBt(p + Vec3(0, 0, 0.5 * (top_z - p.z())))), true);
  }

  Proximity nearest(int query, const Iso3& X_WQ) const override {
    Proximity best;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      Proximity p = exact(query, X_WQ, static_cast<int>(i), best.distance);
      if (p.found() && p.distance < best.distance) best = p;
    }
    return best;
  }

  Surroundings surroundings(int query, const Iso3& X_WQ, double range, int max_obstacles) const override {
    const btCollisionShape* q = queries_.at(static_cast<std::size_t>(query))->shape.get();
    btVector3 qmin, qmax;
    q->getAabb(toBt(X_WQ), qmin, qmax);
    Aabb qbox;
    qbox.extend(fromBt(qmin));
    qbox.extend(fromBt(qmax));
    std::vector<SurroundingsCandidate> candidates;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      btVector3 lo, hi;
      entries_[i].object->getCollisionShape()->getAabb(entries_[i].object->getWorldTransform(), lo, hi);
      Aabb box;
      box.extend(fromBt(lo));
      box.extend(fromBt(hi));
      candidates.push_back({qbox.distance(box), static_cast<int>(i), objectKind(static_cast<int>(i))});
    }
    return searchSurroundings(std::move(candidates), range, max_obstacles,
                              [&](int id, double limit) { return exact(query, X_WQ, id, limit); });
  }

  std::unique_ptr<CollisionWorld> clone() const override {
    auto copy = std::make_unique<BulletCollisionWorld>();
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      copy->addHolder(entries_[i].holder, fromBt(entries_[i].object->getWorldTransform()),
                      objectKind(static_cast<int>(i)), objectName(static_cast<int>(i)), entries_[i].moving);
    }
    copy->queries_ = queries_;
    copy->update();
    return copy;
  }

  std::string backendName() const override { return "bullet"; }

 private:
  struct Entry {
    std::shared_ptr<ShapeHolder> holder;
    std::unique_ptr<btCollisionObject> object;
    bool moving = false;
  };

  int addHolder(std::shared_ptr<ShapeHolder> holder, const Iso3& X_WO, ObjectKind kind,
                const std::string& name, bool moving) {
    const int id = registerObject(name, kind);
    kinds_.push_back(kind);
    Entry e{std::move(holder), std::make_unique<btCollisionObject>(), moving};
    e.object->setCollisionShape(e.holder->shape.get());
    e.object->setWorldTransform(toBt(X_WO));
    e.object->setUserIndex(id);
    world_.addCollisionObject(e.object.get());
    entries_.push_back(std::move(e));
    return id;
  }

  bool contact(btCollisionShape* shape, const btTransform& X, bool seabed_only) const {
    btCollisionObject probe;
    probe.setCollisionShape(shape);
    probe.setWorldTransform(X);
    probe.setUserIndex(-1);
    ContactCallback cb;
    cb.kinds = &kinds_;
    cb.seabed_only = seabed_only;
    world_.contactTest(&probe, cb);
    return cb.hit;
  }

  /// Exact distance from the query to object `id`, or not found when farther than `limit`.
  Proximity exact(int query, const Iso3& X_WQ, int id, double limit) const {
    const auto* q =
        static_cast<const btConvexShape*>(queries_.at(static_cast<std::size_t>(query))->shape.get());
    const btTransform Xq = toBt(X_WQ);
    const Entry& e = entries_[static_cast<std::size_t>(id)];
    const btTransform& Xo = e.object->getWorldTransform();
    Proximity best;
    if (e.holder->convex()) {
      best = convexDistance(q, Xq, static_cast<const btConvexShape*>(e.holder->shape.get()), Xo);
    } else {
      // Triangles within `limit` of the query's box, in the mesh's frame.
      btVector3 qmin, qmax;
      q->getAabb(Xo.inverse() * Xq, qmin, qmax);
      const double pad = std::min(limit, 1e6);
      const btVector3 grow(pad, pad, pad);
      struct Visitor : btTriangleCallback {
        const btConvexShape* q;
        btTransform Xq, Xo;
        Proximity* best;
        void processTriangle(btVector3* t, int, int) override {
          btTriangleShape tri(t[0], t[1], t[2]);
          tri.setMargin(0.0);
          const Proximity p = convexDistance(q, Xq, &tri, Xo);
          if (p.found() && p.distance < best->distance) *best = p;
        }
      } visitor;
      visitor.q = q;
      visitor.Xq = Xq;
      visitor.Xo = Xo;
      visitor.best = &best;
      static_cast<btConcaveShape*>(e.holder->shape.get())
          ->processAllTriangles(&visitor, qmin - grow, qmax + grow);
    }
    if (!best.found() || best.distance > limit) return {};
    best.object = id;
    best.kind = objectKind(id);
    best.distance = std::max(0.0, best.distance);
    return best;
  }

  btDefaultCollisionConfiguration configuration_;
  btCollisionDispatcher dispatcher_;
  btDbvtBroadphase broadphase_;
  mutable btCollisionWorld world_;
  std::vector<Entry> entries_;
  std::vector<ObjectKind> kinds_;
  std::vector<std::shared_ptr<ShapeHolder>> queries_;
};

}  // namespace
}  // namespace auvlab

namespace {
constexpr const char* kBackends[] = {"bullet"};
}  // namespace

AUVLAB_PLUGIN_LIBRARY(registrar, auvlab::PluginKind::CollisionBackend, kBackends) {
  registrar.addCollisionBackend(kBackends[0], "3.24",
                                "Bullet: contact tests and GJK distances (cross-check of fcl)",
                                [] { return std::make_unique<auvlab::BulletCollisionWorld>(); });
}
