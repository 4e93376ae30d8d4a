// contact_solver_test.cpp — the factored contact-row setup (SimConfig::bullet.factored_contacts) against
// Bullet's own: every row's Jacobian and response M⁻¹Jᵀ against Bullet's articulated-body pass
// (an independent algorithm), and whole trajectories against the world that uses Bullet's setup.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using unirelo::Terrain;

SimConfig lying_config(int num_envs, bool factored) {
  SimConfig c = test::nominal_config(num_envs);
  c.templates_path = default_templates_path();
  c.bullet.factored_contacts = factored;
  return c;
}

int first_template(const VecEnv& env, Posture p) {
  for (int i = 0; i < env.templates().size(); ++i)
    if (env.templates()[i].posture == p) return i;
  return -1;
}

void random_actions(std::mt19937_64& rng, std::vector<float>& a, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  for (auto& x : a) x = static_cast<float>(n(rng));
}

class FactoredRows : public testing::TestWithParam<Terrain> {};

// Each row's Jacobian and response agree with Bullet's to rounding for every posture, with the
// masses and frictions randomized so the mass matrix is not the nominal one.
TEST_P(FactoredRows, JacobianAndResponseMatchBulletsArticulatedPass) {
  SimConfig c = lying_config(4, true);
  c.bullet.check_contact_rows = true;
  c.dr.enabled = true;
  c.dr.push_interval_s = 1e9;  // no pushes: keep the contacts resting and varied by the actions
  VecEnv env(c);
  const int tmpl[] = {first_template(env, Posture::kProne), first_template(env, Posture::kSupine),
                      first_template(env, Posture::kSide), -1};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(tmpl[i] >= 0 || i == 3);
    ResetSpec spec;
    spec.terrain = GetParam();
    spec.template_index = tmpl[i];
    env.reset(i, spec);
  }
  std::mt19937_64 rng(7);
  std::vector<float> a(static_cast<std::size_t>(4 * kNumJoints));
  for (int k = 0; k < 40; ++k) {
    random_actions(rng, a, 0.5);
    env.step(a.data());
  }
  const auto st = env.contact_row_stats();
  EXPECT_GT(st.factored_rows, 4 * 40 * 4 * 3);  // ≥ one contact point per env and substep
  EXPECT_EQ(st.bullet_manifolds, 0);            // robot–terrain pairs never fall back
  EXPECT_LT(st.max_response_error, 1e-10);  // measured 5e-14 .. 8e-14
  EXPECT_EQ(env.blowups(), 0);
}

INSTANTIATE_TEST_SUITE_P(Terrains, FactoredRows,
                         testing::Values(Terrain::kFlat, Terrain::kGravel, Terrain::kSlope10, Terrain::kSlope15));

double max_state_difference(const EnvSignals& x, const EnvSignals& y) {
  double d = (x.p_WB - y.p_WB).cwiseAbs().maxCoeff();
  d = std::max(d, (x.v_WR - y.v_WR).cwiseAbs().maxCoeff());
  d = std::max(d, (x.w_WR - y.w_WR).cwiseAbs().maxCoeff());
  for (int j = 0; j < kNumJoints; ++j) {
    d = std::max(d, std::abs(x.q[static_cast<std::size_t>(j)] - y.q[static_cast<std::size_t>(j)]));
    d = std::max(d, std::abs(x.qd[static_cast<std::size_t>(j)] - y.qd[static_cast<std::size_t>(j)]));
  }
  return d;
}

// The rows' right-hand sides, limits, friction pairing and warm start are Bullet's: the two worlds
// follow the same trajectory to rounding over half a second of sliding, impacting contact.
TEST(FactoredContacts, SameTrajectoryAsBulletsSetup) {
  // A third world with one more solver iteration shows the tolerance can fail: a change in the
  // constraint solve this small already moves the state by orders of magnitude more.
  SimConfig other = lying_config(3, false);
  other.bullet.solver_iterations += 1;
  VecEnv fast(lying_config(3, true)), ref(lying_config(3, false)), changed(other);
  ResetSpec spec[3];
  spec[0].template_index = first_template(fast, Posture::kProne);
  spec[1].template_index = first_template(fast, Posture::kSupine);
  spec[1].terrain = Terrain::kSlope15;  // slides: friction rows at their cone limit
  spec[2].template_index = -1;           // standing start that falls onto the ground
  spec[2].terrain = Terrain::kGravel;
  for (int i = 0; i < 3; ++i) {
    fast.reset(i, spec[i]);
    ref.reset(i, spec[i]);
    changed.reset(i, spec[i]);
  }
  std::mt19937_64 rng(11);
  std::vector<float> a(static_cast<std::size_t>(3 * kNumJoints));
  double worst = 0, moved = 0;
  for (int k = 0; k < 25; ++k) {
    random_actions(rng, a, 1.0);
    fast.step(a.data());
    ref.step(a.data());
    changed.step(a.data());
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, max_state_difference(fast.signals(i), ref.signals(i)));
      moved = std::max(moved, max_state_difference(changed.signals(i), ref.signals(i)));
    }
  }
  EXPECT_LT(worst, 1e-9);  // measured 6e-12
  EXPECT_GT(moved, 1e3 * std::max(worst, 1e-9));
  EXPECT_GT(fast.contact_row_stats().factored_rows, 0);
  EXPECT_EQ(ref.contact_row_stats().factored_rows, 0);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The solver outside the G1: a small floating multibody takes the factored path (and matches
// Bullet's rows there too), while a rigid box and a fixed-base multibody fall back to Bullet's
// setup and still rest where they should. The state is set without refreshing the colliders'
// transforms (the solver must take poses from the multibody, not from its colliders).
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <memory>

#include "contact_solver.hpp"

namespace {

struct SmallWorld {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  g1sim::detail::FactoredContactSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<std::unique_ptr<btMultiBody>> bodies;

  SmallWorld() {
    world.setGravity(btVector3(0, 0, -9.81));
    world.getSolverInfo().m_splitImpulse = 0;
    world.getSolverInfo().m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
    shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0));
    auto ground = std::make_unique<btCollisionObject>();
    ground->setCollisionShape(shapes.back().get());
    ground->setFriction(0.8);
    world.addCollisionObject(ground.get());
    objects.push_back(std::move(ground));
  }
  ~SmallWorld() {
    for (auto& b : bodies) world.removeMultiBody(b.get());
    for (auto& o : objects) world.removeCollisionObject(o.get());
  }
  btCollisionShape* box(double hx, double hy, double hz) {
    shapes.push_back(std::make_unique<btBoxShape>(btVector3(hx, hy, hz)));
    return shapes.back().get();
  }
  // A base box with one revolute link (a second box), floating unless `fixed`.
  btMultiBody* two_box_chain(const btVector3& at, bool fixed) {
    btVector3 inertia;
    btCollisionShape* s0 = box(0.2, 0.1, 0.05);
    btCollisionShape* s1 = box(0.15, 0.05, 0.05);
    s0->calculateLocalInertia(2.0, inertia);
    auto mb = std::make_unique<btMultiBody>(1, 2.0, inertia, fixed, false);
    mb->setBasePos(at);
    btVector3 i1;
    s1->calculateLocalInertia(1.0, i1);
    mb->setupRevolute(0, 1.0, i1, -1, btQuaternion::getIdentity(), btVector3(0.3, 1, 0.2).normalized(),
                      btVector3(0.2, 0, 0), btVector3(0.15, 0, 0), true);
    mb->finalizeMultiDof();
    mb->setCanSleep(false);
    world.addMultiBody(mb.get());
    btCollisionShape* sh[2] = {s0, s1};
    for (int l = -1; l < 1; ++l) {
      auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), l);
      col->setCollisionShape(sh[l + 1]);
      col->setActivationState(DISABLE_DEACTIVATION);
      // Explicit filter: a new collider still carries CF_STATIC_OBJECT, so the defaults would file it
      // as static, and static objects do not collide with each other.
      world.addCollisionObject(col.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
      if (l < 0) mb->setBaseCollider(col.get());
      else mb->getLink(l).m_collider = col.get();
      objects.push_back(std::move(col));
    }
    mb->setJointPos(0, 0.4);
    bodies.push_back(std::move(mb));
    return bodies.back().get();
  }
};

TEST(FactoredContacts, SmallMultibodyFactoredOthersFallBack) {
  SmallWorld w;
  w.solver.set_check(true);
  btMultiBody* floating = w.two_box_chain(btVector3(0, 0, 0.3), false);
  btMultiBody* pinned = w.two_box_chain(btVector3(3, 0, 0.04), true);  // fixed base: not factored
  // A rigid box resting on the ground: not a multibody pair, Bullet's path.
  btVector3 inertia;
  btCollisionShape* cube = w.box(0.1, 0.1, 0.1);
  cube->calculateLocalInertia(1.0, inertia);
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(-3, 0, 0.12));
  auto motion = std::make_unique<btDefaultMotionState>(at);
  auto rb = std::make_unique<btRigidBody>(1.0, motion.get(), cube, inertia);
  rb->setActivationState(DISABLE_DEACTIVATION);
  w.world.addRigidBody(rb.get());
  for (int k = 0; k < 400; ++k) w.world.stepSimulation(0.005, 0, 0.005);

  EXPECT_GT(w.solver.fast_rows(), 0);
  EXPECT_GT(w.solver.fallback_manifolds(), 0);
  EXPECT_LT(w.solver.max_check_error(), 1e-10);
  // Everything came to rest on the ground: the floating chain's base box (half height 0.05) at
  // z ≈ 0.05 (measured 0.050), the cube at z = 0.1.
  EXPECT_NEAR(rb->getWorldTransform().getOrigin().z(), 0.1, 0.003);
  EXPECT_LT(floating->getBaseVel().norm(), 0.05);
  EXPECT_NEAR(floating->getBasePos().z(), 0.05, 0.005);
  EXPECT_TRUE(std::isfinite(pinned->getJointPos(0)));
  w.world.removeRigidBody(rb.get());
}

}  // namespace
