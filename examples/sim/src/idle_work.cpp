// idle_work.cpp — see idle_work.hpp.
#include "idle_work.hpp"

#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>

#include <algorithm>

namespace g1sim::detail {

namespace {

// Slack on the distance test [m]. The bound and Bullet's own distance come from the same transforms
// by different arithmetic; their rounding differs by ~1e-15 m, far below this.
constexpr double kReachSlack = 1e-6;

}  // namespace

void G1DynamicsWorld::predictUnconstraintMotion(btScalar time_step) {
  if (!skip_prediction_) {
    btMultiBodyDynamicsWorld::predictUnconstraintMotion(time_step);
    return;
  }
  // Rigid bodies (none in the G1's world) keep their prediction; the multibodies' is left out.
  btDiscreteDynamicsWorld::predictUnconstraintMotion(time_step);
}

double box_plane_lower_bound(const btVector3& lo, const btVector3& hi, const btVector3& n, double c) {
  // n·p is linear in p, so its minimum over the box is at the corner that takes, per axis, the low
  // end where n is non-negative and the high end where it is negative.
  double s = 0;
  for (int i = 0; i < 3; ++i) s += n[i] * (n[i] >= 0 ? lo[i] : hi[i]);
  return s - c;
}

void G1CollisionDispatcher::set_cull_separated_pairs(bool on) {
  setNearCallback(on ? &G1CollisionDispatcher::near_callback : &btCollisionDispatcher::defaultNearCallback);
}

bool G1CollisionDispatcher::out_of_reach(const btBroadphasePair& pair) {
  // Only pairs whose algorithm already exists: its first pass creates the child algorithms (and
  // their manifolds) in Bullet's order, which must not move.
  if (pair.m_algorithm == nullptr) return false;
  const auto* a = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  const auto* b = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  const bool a_plane = a->getCollisionShape()->getShapeType() == STATIC_PLANE_PROXYTYPE;
  const btCollisionObject* plane = a_plane ? a : b;
  const btCollisionObject* other = a_plane ? b : a;
  if (plane->getCollisionShape()->getShapeType() != STATIC_PLANE_PROXYTYPE ||
      !other->getCollisionShape()->isCompound())
    return false;
  // The plane in world coordinates: n_W·p = c_W.
  const auto* ps = static_cast<const btStaticPlaneShape*>(plane->getCollisionShape());
  const btTransform& X = plane->getWorldTransform();
  const btVector3 n = X.getBasis() * ps->getPlaneNormal();
  const double c = ps->getPlaneConstant() + n.dot(X.getOrigin());
  btVector3 lo, hi;
  other->getCollisionShape()->getAabb(other->getWorldTransform(), lo, hi);
  const double gap = box_plane_lower_bound(lo, hi, n, c);
  if (!(gap > kReachSlack)) return false;  // NaN included
  scratch_.resize(0);
  pair.m_algorithm->getAllContactManifolds(scratch_);
  for (int m = 0; m < scratch_.size(); ++m) {
    const btPersistentManifold* pm = scratch_[m];
    if (pm->getNumContacts() > 0 || !(gap > pm->getContactBreakingThreshold() + kReachSlack)) return false;
  }
  return true;
}

void G1CollisionDispatcher::near_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher,
                                          const btDispatcherInfo& info) {
  auto& self = static_cast<G1CollisionDispatcher&>(dispatcher);
  if (info.m_dispatchFunc == btDispatcherInfo::DISPATCH_DISCRETE && self.out_of_reach(pair)) {
    ++self.culled_;
    return;
  }
  ++self.processed_;
  btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
}

}  // namespace g1sim::detail
