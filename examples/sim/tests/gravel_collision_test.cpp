// gravel_collision_test.cpp — the analytic gravel algorithm inside Bullet's collision pipeline, against
// Bullet's own convex–concave path on the same random field: single spheres, capsules and boxes (bare
// and as compound children, as the G1's link colliders are; boxes with Bullet's margin-rounded edges on
// both paths) at random poses touching the surface, the deepest contact of each path compared; the apron plane against Bullet's plane algorithm; and the
// errors for a terrain that is not a GravelFieldShape.
#include <gtest/gtest.h>

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "bt_eigen.hpp"
#include "gravel_collision.hpp"

namespace {

using namespace g1sim::detail;

constexpr int kN = 21;
constexpr double kCell = 0.08, kA = 0.02;

// A collision world holding one terrain object and one probe object.
struct ProbeWorld {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  GravelCollision analytic;
  btCollisionObject terrain, probe;

  ProbeWorld(btCollisionShape* terrain_shape, btCollisionShape* probe_shape, const btTransform& X_WP, bool use_analytic) {
    if (use_analytic) analytic.register_with(dispatcher);
    terrain.setCollisionShape(terrain_shape);
    terrain.setWorldTransform(btTransform::getIdentity());
    probe.setCollisionShape(probe_shape);
    probe.setWorldTransform(X_WP);
    probe.setCollisionFlags(0);  // not static: static objects are not paired with each other
    world.addCollisionObject(&terrain);
    world.addCollisionObject(&probe);
  }
  ~ProbeWorld() {
    world.removeCollisionObject(&probe);
    world.removeCollisionObject(&terrain);
  }
  // Smallest signed distance over all contact points (+inf: none) and that point's normal (from the
  // terrain towards the probe).
  double deepest(btVector3* n_W = nullptr) {
    world.performDiscreteCollisionDetection();
    double best = INFINITY;
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
      const btPersistentManifold* pm = dispatcher.getManifoldByIndexInternal(m);
      const bool probe_is_a = pm->getBody0() == &probe;
      for (int k = 0; k < pm->getNumContacts(); ++k) {
        const btManifoldPoint& p = pm->getContactPoint(k);
        if (p.getDistance() < best) {
          best = p.getDistance();
          if (n_W) *n_W = probe_is_a ? p.m_normalWorldOnB : -p.m_normalWorldOnB;
        }
      }
    }
    return best;
  }
};

std::vector<double> random_heights(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-kA, kA);
  std::vector<double> h(static_cast<std::size_t>(kN * kN));
  for (double& x : h) x = U(rng);
  return h;
}

// The probe's lowest point below its centre along z (support in −z).
double support_down(const btCollisionShape& s, const btMatrix3x3& R) {
  const btVector3 down = R.transpose() * btVector3(0, 0, -1);
  switch (s.getShapeType()) {
    case SPHERE_SHAPE_PROXYTYPE: return static_cast<const btSphereShape&>(s).getRadius();
    case CAPSULE_SHAPE_PROXYTYPE: {
      const auto& c = static_cast<const btCapsuleShape&>(s);
      return c.getRadius() + c.getHalfHeight() * std::abs(down[c.getUpAxis()]);
    }
    default: {
      const btVector3 h = static_cast<const btBoxShape&>(s).getHalfExtentsWithMargin();
      return h.x() * std::abs(down.x()) + h.y() * std::abs(down.y()) + h.z() * std::abs(down.z());
    }
  }
}

TEST(GravelCollision, DeepestContactMatchesBulletsPath) {
  std::mt19937_64 rng(21);
  const std::vector<double> h = random_heights(rng);
  GravelFieldShape field(kN, h.data(), kA, kCell);
  std::uniform_real_distribution<double> U(-1, 1), Z(-0.006, 0.002);
  int compared[3] = {0, 0, 0};
  for (int k = 0; k < 240; ++k) {
    const int kind = k % 3;
    std::unique_ptr<btConvexShape> shape;
    if (kind == 0) shape = std::make_unique<btSphereShape>(0.015 + 0.03 * std::abs(U(rng)));
    else if (kind == 1) shape = std::make_unique<btCapsuleShapeZ>(0.03 + 0.02 * std::abs(U(rng)), 0.05 + 0.15 * std::abs(U(rng)));
    else shape = std::make_unique<btBoxShape>(btVector3(0.05 + 0.05 * std::abs(U(rng)), 0.03 + 0.07 * std::abs(U(rng)), 0.02 + 0.1 * std::abs(U(rng))));
    const btQuaternion q = btQuaternion(U(rng), U(rng), U(rng), U(rng) + 1e-9).normalized();
    const btMatrix3x3 R(q);
    // Centre over the middle of the field, lowered so the lowest point is near the local surface.
    const double x = 0.4 * U(rng), y = 0.4 * U(rng);
    const double z = Z(rng) + support_down(*shape, R);
    const btTransform X_WP(q, btVector3(x, y, z));
    const bool as_child = (k / 3) % 2 == 1;
    btCompoundShape compound(false);
    compound.addChildShape(btTransform::getIdentity(), shape.get());
    btCollisionShape* probe = as_child ? static_cast<btCollisionShape*>(&compound) : shape.get();
    btVector3 n_bullet(0, 0, 0), n_analytic(0, 0, 0);
    double d_bullet, d_analytic;
    {
      ProbeWorld w(&field, probe, X_WP, false);
      d_bullet = w.deepest(&n_bullet);
    }
    {
      ProbeWorld w(&field, probe, X_WP, true);
      d_analytic = w.deepest(&n_analytic);
    }
    if (!std::isfinite(d_bullet) && !std::isfinite(d_analytic)) continue;
    // Spheres: both exact. Capsules and boxes (rounded by Bullet's margin on both paths): GJK/EPA's
    // tolerance.
    const double tol = kind == 0 ? 1e-9 : 2e-4;
    // Near the contact-breaking threshold (or within the tolerance of touching) one path may have a
    // point the other does not.
    if (!std::isfinite(d_bullet) || !std::isfinite(d_analytic)) {
      EXPECT_GT(std::min(d_bullet, d_analytic), -tol) << k << " kind " << kind << " bullet " << d_bullet << " analytic " << d_analytic;
      continue;
    }
    ++compared[kind];
    EXPECT_NEAR(d_analytic, d_bullet, tol) << "case " << k << " kind " << kind << (as_child ? " (compound child)" : "");
    if (kind == 0) {
      EXPECT_GT(n_analytic.dot(n_bullet), 1 - 1e-9) << k;
    }
  }
  for (int kind = 0; kind < 3; ++kind) EXPECT_GT(compared[kind], 30) << kind;
}

TEST(GravelCollision, ApronMatchesBulletsPlane) {
  std::mt19937_64 rng(22);
  const std::vector<double> h = random_heights(rng);
  GravelFieldShape field(kN, h.data(), kA, kCell);
  const double z_apron = -kA - 0.005;
  field.set_apron(z_apron);
  btStaticPlaneShape plane(btVector3(0, 0, 1), z_apron);
  std::uniform_real_distribution<double> U(-1, 1), Z(-0.004, 0.0);
  int compared = 0;
  for (int k = 0; k < 60; ++k) {
    std::unique_ptr<btConvexShape> shape;
    if (k % 3 == 0) shape = std::make_unique<btSphereShape>(0.02);
    else if (k % 3 == 1) shape = std::make_unique<btCapsuleShapeZ>(0.03, 0.2);
    else shape = std::make_unique<btBoxShape>(btVector3(0.1, 0.06, 0.04));
    const btQuaternion q = btQuaternion(U(rng), U(rng), U(rng), U(rng) + 1e-9).normalized();
    // Off the field (it spans ±0.8 m): only the apron is there.
    const btTransform X_WP(q, btVector3(3.0 + U(rng), -2.0 + U(rng), z_apron + Z(rng) + support_down(*shape, btMatrix3x3(q))));
    double d_plane, d_analytic;
    {
      ProbeWorld w(&plane, shape.get(), X_WP, false);
      d_plane = w.deepest();
    }
    {
      ProbeWorld w(&field, shape.get(), X_WP, true);
      d_analytic = w.deepest();
    }
    ASSERT_EQ(std::isfinite(d_plane), std::isfinite(d_analytic)) << k << " plane " << d_plane << " analytic " << d_analytic;
    if (!std::isfinite(d_plane)) continue;
    EXPECT_NEAR(d_analytic, d_plane, 1e-9) << k;
    ++compared;
  }
  EXPECT_GT(compared, 40);
  // The shape's box now reaches the apron everywhere.
  btVector3 lo, hi;
  field.getAabb(btTransform::getIdentity(), lo, hi);
  EXPECT_LE(lo.z(), z_apron);
  EXPECT_LE(lo.x(), -1e10);
  EXPECT_GE(hi.y(), 1e10);
  EXPECT_THROW(field.set_apron(-0.01), std::invalid_argument);  // above the lowest height −0.02
  EXPECT_THROW(field.set_apron(NAN), std::invalid_argument);
}

TEST(GravelCollision, OtherTerrainShapesAreRejectedByName) {
  std::mt19937_64 rng(23);
  std::vector<double> h = random_heights(rng);
  btHeightfieldTerrainShape plain(kN, kN, h.data(), -kA, kA, 2, false);
  plain.setLocalScaling(btVector3(kCell, kCell, 1));
  btSphereShape sphere(0.05);
  ProbeWorld w(&plain, &sphere, btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0.05)), true);
  try {
    w.world.performDiscreteCollisionDetection();
    FAIL() << "a plain btHeightfieldTerrainShape was accepted";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("GravelFieldShape"), std::string::npos) << e.what();
  }
  // A compound child the algorithm does not know.
  GravelFieldShape field(kN, h.data(), kA, kCell);
  btCylinderShapeZ cylinder(btVector3(0.05, 0.05, 0.1));
  btCompoundShape compound(false);
  compound.addChildShape(btTransform::getIdentity(), &cylinder);
  ProbeWorld w2(&field, &compound, btTransform(btQuaternion::getIdentity(), btVector3(0, 0, 0.05)), true);
  EXPECT_THROW(w2.world.performDiscreteCollisionDetection(), std::logic_error);
}

}  // namespace
