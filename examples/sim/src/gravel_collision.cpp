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
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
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

// A collider whose bounding box is further above the apron than its contact-breaking threshold cannot
// have new apron contacts; the bound used is the largest threshold Bullet could give the pair (its
// global one, or the collider's relative one) and at least this [m].
constexpr double kApronReach = 0.05;

// A Bullet transform as an isometry, basis copied as is (no round trip through a quaternion).
Eigen::Isometry3d isometry(const btTransform& T) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = eig(T.getBasis());
  X.translation() = eig(T.getOrigin());
  return X;
}

// The manifolds of one convex collider against the terrain: the field's triangles and the apron plane
// (Bullet kept them apart too: the apron was its own collision object).
struct ColliderManifolds {
  btPersistentManifold* field = nullptr;
  btPersistentManifold* apron = nullptr;
};

// What every collider of one processCollision call shares.
struct TerrainContext {
  const btCollisionObjectWrapper* terr;
  const GravelFieldShape* field;
  const btCollisionObject* robot;
  btDispatcher* dispatcher;
  btManifoldResult* result;
  bool robot_first;  // the result's body 0 is the robot
  double apron_reach;  // ≥ the pair's contact-breaking threshold
  Eigen::Isometry3d X_WT, X_TW;
};

void add_point(const TerrainContext& c, const Eigen::Vector3d& n_T, const Eigen::Vector3d& p_TB, double distance) {
  // btManifoldResult takes the point in the manifold's order (it swaps when its own body order differs):
  // ours are (robot, terrain), so the normal points from the terrain to the robot and the point is the
  // terrain's, whichever order the pair came in.
  c.result->addContactPoint(bt(Eigen::Vector3d(c.X_WT.linear() * n_T)), bt(Eigen::Vector3d(c.X_WT * p_TB)), distance);
}

void set_terrain_part(const TerrainContext& c, int part, int index) {
  if (c.robot_first) c.result->setShapeIdentifiersB(part, index);
  else c.result->setShapeIdentifiersA(part, index);
}

void use_manifold(const TerrainContext& c, btPersistentManifold*& m) {
  if (m == nullptr) m = c.dispatcher->getNewManifold(c.robot, c.terr->getCollisionObject());
  c.result->setPersistentManifold(m);
  m->setBodies(c.robot, c.terr->getCollisionObject());
}

void refresh(const TerrainContext& c, btPersistentManifold* m) {
  if (m == nullptr || m->getNumContacts() == 0) return;
  c.result->setPersistentManifold(m);
  c.result->refreshContactPoints();
}

// One sphere / capsule / box (world pose X_WP) against the field's triangles and the apron.
// `child` is its index in the link's compound (−1: the collider is the object's own shape).
void collide_collider(const TerrainContext& c, const btCollisionShape& shape, const btTransform& X_WP, int child,
                      ColliderManifolds& m) {
  const GravelFieldShape& field = *c.field;
  const Eigen::Isometry3d X_TP = c.X_TW * isometry(X_WP);
  Primitive kind = Primitive::kSphere;
  Eigen::Vector3d a = X_TP.translation(), b = a, lo, hi;
  double radius = 0;
  BoxGeom box;
  double rounding = 0;  // box: Bullet's margin (see below)
  switch (shape.getShapeType()) {
    case SPHERE_SHAPE_PROXYTYPE:
      radius = static_cast<const btSphereShape&>(shape).getRadius();
      lo = a.array() - radius;
      hi = a.array() + radius;
      break;
    case CAPSULE_SHAPE_PROXYTYPE: {
      const auto& cap = static_cast<const btCapsuleShape&>(shape);
      kind = Primitive::kCapsule;
      radius = cap.getRadius();
      const Eigen::Vector3d half = X_TP.linear().col(cap.getUpAxis()) * cap.getHalfHeight();
      a = X_TP.translation() - half;
      b = X_TP.translation() + half;
      lo = a.cwiseMin(b).array() - radius;
      hi = a.cwiseMax(b).array() + radius;
      break;
    }
    default: {  // BOX_SHAPE_PROXYTYPE (checked when the algorithm was made)
      kind = Primitive::kBox;
      box.center = X_TP.translation();
      box.R = X_TP.linear();
      // Bullet collides a box with the heightfield as its core (the half extents less the margin,
      // 0.1 × the smallest half extent) grown by a sphere of the margin: a box with rounded edges and
      // corners. Same shape here: the core box's contact, `rounding` further out.
      const auto& bx = static_cast<const btBoxShape&>(shape);
      box.half = eig(bx.getHalfExtentsWithoutMargin());
      rounding = bx.getMargin();
      const Eigen::Vector3d ext = (box.R.cwiseAbs() * box.half).array() + rounding;
      lo = box.center - ext;
      hi = box.center + ext;
      break;
    }
  }
  // Bullet's test before a child meets the terrain at all: its box against the terrain's (the field's
  // height range, down to the apron if there is one). No overlap: Bullet dropped the child's algorithm
  // and with it the manifold's points.
  const double A = field.amplitude();
  const double bottom = field.has_apron() ? std::min(-A, field.apron_z()) : -A;
  if (!(lo.z() <= A && hi.z() >= bottom)) {
    if (m.field) m.field->clearManifold();
    if (m.apron) m.apron->clearManifold();
    return;
  }
  // As under Bullet's compound algorithm: the points kept from the last step are refreshed (moved
  // with the bodies, dropped when they drifted apart) before new ones are added.
  refresh(c, m.field);
  refresh(c, m.apron);
  const int n = field.grid_n();
  const double cell = field.cell(), half_n = 0.5 * (n - 1);
  const double fx0 = lo.x() / cell + half_n, fx1 = hi.x() / cell + half_n;
  const double fy0 = lo.y() / cell + half_n, fy1 = hi.y() / cell + half_n;
  const bool on_field = fx1 >= 0 && fy1 >= 0 && fx0 <= n - 1 && fy0 <= n - 1;
  if (!on_field && !field.has_apron()) {
    if (m.field) m.field->clearManifold();
    return;
  }

  if (on_field) {
    use_manifold(c, m.field);
    const double threshold = m.field->getContactBreakingThreshold() + c.result->m_closestPointDistanceThreshold;
    if (child >= 0) {
      if (c.robot_first) c.result->setShapeIdentifiersA(-1, child);
      else c.result->setShapeIdentifiersB(-1, child);
    }
    // Bullet's candidate triangles: those whose bounding box overlaps the collider's (not grown by the
    // threshold: a triangle within the threshold but outside that box is left out, as before, so the
    // contact set is Bullet's). A triangle's box is its cell's square and its height range.
    const int i0 = std::max(0, static_cast<int>(std::floor(fx0))), i1 = std::min(n - 2, static_cast<int>(std::floor(fx1)));
    const int j0 = std::max(0, static_cast<int>(std::floor(fy0))), j1 = std::min(n - 2, static_cast<int>(std::floor(fy1)));
    const double* H = field.grid_heights();
    const double core_reach = (kind == Primitive::kBox ? box.half.norm() + rounding : radius) + threshold;
    const double half_diag2 = 0.5 * cell * cell;  // (cell/2)² + (cell/2)²
    auto collide = [&](const Triangle& t, int part, int index) {
      TriangleContact tc;
      const bool hit = kind == Primitive::kBox ? box_triangle(box, t, threshold + rounding, tc)
                                               : capsule_triangle(a, b, radius, t, threshold, tc);
      if (!hit) return;
      tc.distance -= rounding;
      set_terrain_part(c, part, index);
      add_point(c, tc.n_T, tc.p_TB, tc.distance);
    };
    Triangle t;
    for (int j = j0; j <= j1; ++j) {
      const double y0 = field.grid_coord(j), y1 = field.grid_coord(j + 1);
      for (int i = i0; i <= i1; ++i) {
        const double x0 = field.grid_coord(i), x1 = field.grid_coord(i + 1);
        const double h00 = H[j * n + i], h10 = H[j * n + i + 1], h01 = H[(j + 1) * n + i], h11 = H[(j + 1) * n + i + 1];
        const double hlo = std::min({h00, h10, h01, h11}), hhi = std::max({h00, h10, h01, h11});
        if (hhi < lo.z() || hlo > hi.z()) continue;
        // The cell's bounding sphere against the collider's core (centre segment or box centre).
        const Eigen::Vector3d g(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (hlo + hhi));
        const double reach = core_reach + std::sqrt(half_diag2 + 0.25 * (hhi - hlo) * (hhi - hlo));
        const Eigen::Vector3d core = kind == Primitive::kBox ? box.center : closest_on_segment(g, a, b);
        if ((core - g).squaredNorm() > reach * reach) continue;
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
    refresh(c, m.field);
  } else if (m.field) {
    m.field->clearManifold();
  }

  if (field.has_apron()) {
    // The plane z = apron_z (normal +z): the collider's features within the threshold of it — the
    // sphere's centre, the capsule's two end centres, the box's corners (sharp, as Bullet's plane
    // algorithm takes them: its support points include the margin).
    const double z = field.apron_z();
    if (lo.z() - z > c.apron_reach) {  // far above: nothing to add, keep what still holds
      refresh(c, m.apron);
      return;
    }
    use_manifold(c, m.apron);
    const double threshold = m.apron->getContactBreakingThreshold() + c.result->m_closestPointDistanceThreshold;
    set_terrain_part(c, -1, -1);
    auto point = [&](const Eigen::Vector3d& p, double r) {
      const double d = p.z() - r - z;
      if (d <= threshold) add_point(c, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(p.x(), p.y(), z), d);
    };
    if (kind == Primitive::kBox) {
      for (int k = 0; k < 8; ++k) {
        Eigen::Vector3d p = box.center;
        for (int i = 0; i < 3; ++i) p += box.R.col(i) * ((k >> i) & 1 ? 1.0 : -1.0) * (box.half[i] + rounding);
        point(p, 0);
      }
    } else {
      point(a, radius);
      if (kind == Primitive::kCapsule) point(b, radius);
    }
    refresh(c, m.apron);
  }
}

TerrainContext make_context(const btCollisionObjectWrapper* robot, const btCollisionObjectWrapper* terr,
                            btDispatcher* dispatcher, btManifoldResult* result, double apron_reach) {
  TerrainContext c;
  c.apron_reach = apron_reach;
  c.terr = terr;
  c.field = static_cast<const GravelFieldShape*>(terr->getCollisionShape());
  c.robot = robot->getCollisionObject();
  c.dispatcher = dispatcher;
  c.result = result;
  c.robot_first = result->getBody0Internal() == c.robot;
  c.X_WT = isometry(terr->getWorldTransform());
  c.X_TW = c.X_WT.inverse(Eigen::Isometry);
  return c;
}

bool supported(int type) {
  return type == SPHERE_SHAPE_PROXYTYPE || type == CAPSULE_SHAPE_PROXYTYPE || type == BOX_SHAPE_PROXYTYPE;
}

void check_terrain(const btCollisionObjectWrapper* terr) {
  if (dynamic_cast<const GravelFieldShape*>(terr->getCollisionShape()) == nullptr)
    throw std::logic_error("analytic gravel collision: the terrain shape is not a GravelFieldShape");
}

// A sphere / capsule / box collision object, or a compound of them (a link collider: each child keeps
// its own manifolds, as under Bullet's compound algorithm), against the gravel field.
class GravelAlgorithm final : public btActivatingCollisionAlgorithm {
 public:
  GravelAlgorithm(const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* w0,
                  const btCollisionObjectWrapper* w1, bool swapped)
      : btActivatingCollisionAlgorithm(ci, w0, w1), swapped_(swapped) {
    const btCollisionObjectWrapper* robot = swapped ? w1 : w0;
    check_terrain(swapped ? w0 : w1);
    const btCollisionShape* shape = robot->getCollisionShape();
    int count = 1;
    if (shape->isCompound()) {
      const auto* comp = static_cast<const btCompoundShape*>(shape);
      count = comp->getNumChildShapes();
      for (int i = 0; i < count; ++i)
        if (!supported(comp->getChildShape(i)->getShapeType()))
          throw std::logic_error(std::string("analytic gravel collision: compound child of type ") +
                                 comp->getChildShape(i)->getName() + " (only sphere, capsule, box)");
    }
    manifolds_.resize(count);
    apron_reach_ = std::max({kApronReach, static_cast<double>(gContactBreakingThreshold),
                             static_cast<double>(shape->getContactBreakingThreshold(gContactBreakingThreshold))});
  }
  ~GravelAlgorithm() override {
    for (int i = 0; i < manifolds_.size(); ++i) {
      if (manifolds_[i].field) m_dispatcher->releaseManifold(manifolds_[i].field);
      if (manifolds_[i].apron) m_dispatcher->releaseManifold(manifolds_[i].apron);
    }
  }
  GravelAlgorithm(const GravelAlgorithm&) = delete;
  GravelAlgorithm& operator=(const GravelAlgorithm&) = delete;

  void processCollision(const btCollisionObjectWrapper* w0, const btCollisionObjectWrapper* w1, const btDispatcherInfo&,
                        btManifoldResult* result) override {
    const btCollisionObjectWrapper* robot = swapped_ ? w1 : w0;
    const TerrainContext c = make_context(robot, swapped_ ? w0 : w1, m_dispatcher, result, apron_reach_);
    const btCollisionShape* shape = robot->getCollisionShape();
    if (shape->isCompound()) {
      const auto* comp = static_cast<const btCompoundShape*>(shape);
      const btTransform& X_WO = robot->getWorldTransform();
      for (int i = 0; i < manifolds_.size(); ++i)
        collide_collider(c, *comp->getChildShape(i), X_WO * comp->getChildTransform(i), i, manifolds_[i]);
    } else {
      collide_collider(c, *shape, robot->getWorldTransform(), -1, manifolds_[0]);
    }
  }
  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;  // no continuous collision detection (Bullet's path does none for these pairs either)
  }
  void getAllContactManifolds(btManifoldArray& out) override {
    for (int i = 0; i < manifolds_.size(); ++i) {
      if (manifolds_[i].field) out.push_back(manifolds_[i].field);
      if (manifolds_[i].apron) out.push_back(manifolds_[i].apron);
    }
  }

 private:
  bool swapped_;
  double apron_reach_ = kApronReach;
  btAlignedObjectArray<ColliderManifolds> manifolds_;  // one per compound child (or one)
};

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
      heights_(heights),
      amplitude_(amplitude) {
  setLocalScaling(btVector3(cell, cell, 1.0));
}

void GravelFieldShape::set_apron(double z) {
  if (!std::isfinite(z) || z > -amplitude_)
    throw std::invalid_argument("GravelFieldShape::set_apron: the plane must lie at or below the lowest height -" +
                                std::to_string(amplitude_) + " (z = " + std::to_string(z) + ")");
  apron_ = true;
  apron_z_ = z;
}

void GravelFieldShape::getAabb(const btTransform& t, btVector3& lo, btVector3& hi) const {
  btHeightfieldTerrainShape::getAabb(t, lo, hi);
  if (!apron_) return;
  lo.setX(-BT_LARGE_FLOAT);
  lo.setY(-BT_LARGE_FLOAT);
  hi.setX(BT_LARGE_FLOAT);
  hi.setY(BT_LARGE_FLOAT);
  lo.setZ(std::min(lo.z(), t.getOrigin().z() + apron_z_));
}

GravelCollision::GravelCollision()
    : create_(std::make_unique<GravelCreateFunc>(false)), create_swapped_(std::make_unique<GravelCreateFunc>(true)) {}

GravelCollision::~GravelCollision() = default;

void GravelCollision::register_with(btCollisionDispatcher& dispatcher) {
  for (int type : {SPHERE_SHAPE_PROXYTYPE, CAPSULE_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE, COMPOUND_SHAPE_PROXYTYPE}) {
    dispatcher.registerCollisionCreateFunc(type, TERRAIN_SHAPE_PROXYTYPE, create_.get());
    dispatcher.registerCollisionCreateFunc(TERRAIN_SHAPE_PROXYTYPE, type, create_swapped_.get());
  }
}

}  // namespace g1sim::detail
