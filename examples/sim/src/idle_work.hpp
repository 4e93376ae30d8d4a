// idle_work.hpp — two pieces of per-physics-step work Bullet does for the G1 whose results are never
// used, and the means to leave them out without changing any result (SimConfig::bullet:
// skip_motion_prediction, cull_separated_pairs; docs/simulation.md, "Idle work left out").
//
// 1. Motion prediction. btMultiBodyDynamicsWorld::predictUnconstraintMotion integrates every
//    multibody's pose one step ahead into its "interpolation" copy (joint angles, link rotations,
//    the colliders' interpolation transforms). Only continuous collision detection of rigid bodies
//    reads those; a world without rigid bodies and without CCD never does, and the integration
//    step overwrites them with the current poses anyway.
// 2. Pairs out of reach. A link collider (compound) is paired with the terrain plane for good: a
//    plane's box is unbounded, so the broadphase never drops the pair and Bullet runs every child
//    shape's convex–plane test every step. When the collider's whole bounding box lies farther from
//    the plane than any of its child manifolds' contact-breaking threshold and those manifolds hold
//    no points, that pass changes nothing (no point is added, none is there to refresh, no child
//    algorithm is created or freed), so the pair is skipped.
#pragma once

#include <BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

namespace g1sim::detail {

/// Bullet's multibody world, optionally without the motion prediction (point 1 above). Only valid
/// for worlds without rigid bodies and without CCD (as the G1's are); the rigid-body part of the
/// prediction is still run, so it stays correct if one is ever added.
class G1DynamicsWorld final : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  void set_skip_motion_prediction(bool skip) { skip_prediction_ = skip; }
  void predictUnconstraintMotion(btScalar time_step) override;

 private:
  bool skip_prediction_ = false;
};

/// Lower bound on the signed distance n·p − c over the axis-aligned box [lo, hi] (n a unit normal).
[[nodiscard]] double box_plane_lower_bound(const btVector3& lo, const btVector3& hi, const btVector3& n, double c);

/// The collision dispatcher with the pair culling of point 2 (set_cull_separated_pairs).
class G1CollisionDispatcher final : public btCollisionDispatcher {
 public:
  explicit G1CollisionDispatcher(btCollisionConfiguration* config) : btCollisionDispatcher(config) {}
  /// On: pairs of a compound collider and a static plane that are provably out of contact range go
  /// to no narrow phase; off: Bullet's default near callback for every pair.
  void set_cull_separated_pairs(bool on);
  /// Pairs skipped / handed to Bullet's narrow phase by the culling callback since construction.
  [[nodiscard]] long long culled_pairs() const { return culled_; }
  [[nodiscard]] long long processed_pairs() const { return processed_; }

 private:
  static void near_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher, const btDispatcherInfo& info);
  [[nodiscard]] bool out_of_reach(const btBroadphasePair& pair);

  btManifoldArray scratch_;  // the pair's child manifolds (reused)
  long long culled_ = 0, processed_ = 0;
};

}  // namespace g1sim::detail
