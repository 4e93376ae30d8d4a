// gravel_collision.cpp — the gravel heightfield shape and the analytic primitive–heightfield algorithm
// (see gravel_collision.hpp).
#include "gravel_collision.hpp"

#include <BulletCollision/BroadphaseCollision/btBroadphaseProxy.h>
#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bt_eigen.hpp"
#include "triangle_contact.hpp"

namespace g1sim::detail {

namespace {

double checked_amplitude(int n, const double* heights, double amplitude, double cell) {
  if (n < 2 || heights == nullptr || !(cell > 0) || !std::isfinite(cell) || !(amplitude >= 0) || !std::isfinite(amplitude))
    throw std::invalid_argument("GravelFieldShape: need n >= 2, heights, finite cell > 0 and amplitude >= 0 (n = " +
                                std::to_string(n) + ", cell = " + std::to_string(cell) +
                                ", amplitude = " + std::to_string(amplitude) + ")");
  return amplitude;
}

enum class Primitive { kSphere, kCapsule, kBox };

// A Bullet transform as an isometry, basis copied as is (no round trip through a quaternion).
Eigen::Isometry3d isometry(const btTransform& T) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = eig(T.getBasis());
  X.translation() = eig(T.getOrigin());
  return X;
}

// One collider (a convex child of a link compound) against the gravel field.
class GravelAlgorithm final : public btActivatingCollisionAlgorithm {
 public:
  GravelAlgorithm(const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* w0,
                  const btCollisionObjectWrapper* w1, bool swapped)
      : btActivatingCollisionAlgorithm(ci, w0, w1), swapped_(swapped) {
    const btCollisionObjectWrapper* prim = swapped ? w1 : w0;
    const btCollisionObjectWrapper* terr = swapped ? w0 : w1;
    if (dynamic_cast<const GravelFieldShape*>(terr->getCollisionShape()) == nullptr)
      throw std::logic_error("analytic gravel collision: the terrain shape is not a GravelFieldShape");
    manifold_ = m_dispatcher->getNewManifold(prim->getCollisionObject(), terr->getCollisionObject());
  }
  ~GravelAlgorithm() override {
    if (manifold_) m_dispatcher->releaseManifold(manifold_);
  }
  GravelAlgorithm(const GravelAlgorithm&) = delete;
  GravelAlgorithm& operator=(const GravelAlgorithm&) = delete;

  void processCollision(const btCollisionObjectWrapper* w0, const btCollisionObjectWrapper* w1,
                        const btDispatcherInfo& info, btManifoldResult* result) override;
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;  // no continuous collision detection (Bullet's path does none for these pairs either)
  }
  void getAllContactManifolds(btManifoldArray& manifolds) override {
    if (manifold_) manifolds.push_back(manifold_);
  }

 private:
  bool swapped_;
  btPersistentManifold* manifold_ = nullptr;
};

void GravelAlgorithm::processCollision(const btCollisionObjectWrapper* w0, const btCollisionObjectWrapper* w1,
                                       const btDispatcherInfo&, btManifoldResult* result) {
  const btCollisionObjectWrapper* prim = swapped_ ? w1 : w0;
  const btCollisionObjectWrapper* terr = swapped_ ? w0 : w1;
  const auto& field = static_cast<const GravelFieldShape&>(*terr->getCollisionShape());
  result->setPersistentManifold(manifold_);
  manifold_->setBodies(prim->getCollisionObject(), terr->getCollisionObject());
  const double threshold = manifold_->getContactBreakingThreshold() + result->m_closestPointDistanceThreshold;

  // The collider in the terrain frame T.
  const Eigen::Isometry3d X_WT = isometry(terr->getWorldTransform());
  const Eigen::Isometry3d X_TP = X_WT.inverse(Eigen::Isometry) * isometry(prim->getWorldTransform());
  const btCollisionShape* shape = prim->getCollisionShape();
  Primitive kind = Primitive::kSphere;
  Eigen::Vector3d a = X_TP.translation(), b = a, lo, hi;
  double radius = 0;
  BoxGeom box;
  switch (shape->getShapeType()) {
    case SPHERE_SHAPE_PROXYTYPE:
      radius = static_cast<const btSphereShape*>(shape)->getRadius();
      lo = a.array() - radius;
      hi = a.array() + radius;
      break;
    case CAPSULE_SHAPE_PROXYTYPE: {
      const auto* cap = static_cast<const btCapsuleShape*>(shape);
      kind = Primitive::kCapsule;
      radius = cap->getRadius();
      const Eigen::Vector3d half = X_TP.linear().col(cap->getUpAxis()) * cap->getHalfHeight();
      a = X_TP.translation() - half;
      b = X_TP.translation() + half;
      lo = a.cwiseMin(b).array() - radius;
      hi = a.cwiseMax(b).array() + radius;
      break;
    }
    default: {  // BOX_SHAPE_PROXYTYPE (the only other registered type)
      kind = Primitive::kBox;
      box.center = X_TP.translation();
      box.R = X_TP.linear();
      box.half = eig(static_cast<const btBoxShape*>(shape)->getHalfExtentsWithMargin());
      const Eigen::Vector3d ext = box.R.cwiseAbs() * box.half;
      lo = box.center - ext;
      hi = box.center + ext;
      break;
    }
  }
  // Bullet's candidate triangles: those whose bounding box overlaps the collider's (not grown by the
  // threshold: a triangle within the threshold but outside that box is left out, as before, so the
  // contact set is Bullet's).

  // Cells whose square overlaps the box's footprint.
  const int n = field.grid_n();
  const double cell = field.cell(), half_n = 0.5 * (n - 1);
  const double fx0 = lo.x() / cell + half_n, fx1 = hi.x() / cell + half_n;
  const double fy0 = lo.y() / cell + half_n, fy1 = hi.y() / cell + half_n;
  if (!(fx1 >= 0 && fy1 >= 0 && fx0 <= n - 1 && fy0 <= n - 1)) {  // off the field (or non-finite)
    if (manifold_->getNumContacts()) result->refreshContactPoints();
    return;
  }
  const int i0 = std::max(0, static_cast<int>(std::floor(fx0))), i1 = std::min(n - 2, static_cast<int>(std::floor(fx1)));
  const int j0 = std::max(0, static_cast<int>(std::floor(fy0))), j1 = std::min(n - 2, static_cast<int>(std::floor(fy1)));
  const double* H = field.grid_heights();
  const bool robot_first = result->getBody0Internal() == prim->getCollisionObject();
  const Eigen::Matrix3d& R_WT = X_WT.linear();

  // Bounding spheres first: the triangle's (about its centroid) against the collider's core.
  const double box_radius = box.half.norm();
  auto collide = [&](const Triangle& t, int part, int index) {
    const Eigen::Vector3d g = (t.v[0] + t.v[1] + t.v[2]) / 3.0;
    const double rho2 = std::max({(t.v[0] - g).squaredNorm(), (t.v[1] - g).squaredNorm(), (t.v[2] - g).squaredNorm()});
    TriangleContact c;
    bool hit = false;
    switch (kind) {
      case Primitive::kSphere:
      case Primitive::kCapsule: {
        const double reach = radius + threshold + std::sqrt(rho2);
        if ((closest_on_segment(g, a, b) - g).squaredNorm() > reach * reach) return;
        hit = capsule_triangle(a, b, radius, t, threshold, c);
        break;
      }
      case Primitive::kBox: {
        const double reach = box_radius + threshold + std::sqrt(rho2);
        if ((box.center - g).squaredNorm() > reach * reach) return;
        hit = box_triangle(box, t, threshold, c);
        break;
      }
    }
    if (!hit) return;
    const Eigen::Vector3d n_W = R_WT * c.n_T, p_WB = X_WT * c.p_TB;
    // btManifoldResult's normal points from its body 1 to its body 0, its point is on body 1.
    if (robot_first) {
      result->setShapeIdentifiersB(part, index);
      result->addContactPoint(bt(n_W), bt(p_WB), c.distance);
    } else {
      result->setShapeIdentifiersA(part, index);
      result->addContactPoint(bt(Eigen::Vector3d(-n_W)), bt(Eigen::Vector3d(p_WB + n_W * c.distance)), c.distance);
    }
  };

  Triangle t;
  for (int j = j0; j <= j1; ++j) {
    const double y0 = field.grid_coord(j), y1 = field.grid_coord(j + 1);
    for (int i = i0; i <= i1; ++i) {
      const double x0 = field.grid_coord(i), x1 = field.grid_coord(i + 1);
      const double h00 = H[j * n + i], h10 = H[j * n + i + 1], h01 = H[(j + 1) * n + i], h11 = H[(j + 1) * n + i + 1];
      // Bullet's split and vertex order; a triangle entirely above or below the box is skipped.
      if (std::max({h00, h01, h10}) >= lo.z() && std::min({h00, h01, h10}) <= hi.z()) {
        t.v[0] = {x0, y0, h00};
        t.v[1] = {x0, y1, h01};
        t.v[2] = {x1, y0, h10};
        collide(t, 2 * i, j);
      }
      if (std::max({h10, h01, h11}) >= lo.z() && std::min({h10, h01, h11}) <= hi.z()) {
        t.v[0] = {x1, y0, h10};
        t.v[1] = {x0, y1, h01};
        t.v[2] = {x1, y1, h11};
        collide(t, 2 * i + 1, j);
      }
    }
  }
  if (manifold_->getNumContacts()) result->refreshContactPoints();
}

struct GravelCreateFunc final : btCollisionAlgorithmCreateFunc {
  explicit GravelCreateFunc(bool swapped) { m_swapped = swapped; }
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* w0,
                                                 const btCollisionObjectWrapper* w1) override {
    void* mem = ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(GravelAlgorithm));
    try {
      return new (mem) GravelAlgorithm(ci, w0, w1, m_swapped);
    } catch (...) {
      ci.m_dispatcher1->freeCollisionAlgorithm(mem);
      throw;
    }
  }
};

}  // namespace

GravelFieldShape::GravelFieldShape(int n, const double* heights, double amplitude, double cell)
    : btHeightfieldTerrainShape(n, n, heights, -checked_amplitude(n, heights, amplitude, cell), amplitude, 2, false),
      n_(n),
      cell_(cell),
      heights_(heights) {
  setLocalScaling(btVector3(cell, cell, 1.0));
}

GravelCollision::GravelCollision()
    : create_(std::make_unique<GravelCreateFunc>(false)), create_swapped_(std::make_unique<GravelCreateFunc>(true)) {}

GravelCollision::~GravelCollision() = default;

void GravelCollision::register_with(btCollisionDispatcher& dispatcher) {
  for (int type : {SPHERE_SHAPE_PROXYTYPE, CAPSULE_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE}) {
    dispatcher.registerCollisionCreateFunc(type, TERRAIN_SHAPE_PROXYTYPE, create_.get());
    dispatcher.registerCollisionCreateFunc(TERRAIN_SHAPE_PROXYTYPE, type, create_swapped_.get());
  }
}

}  // namespace g1sim::detail
