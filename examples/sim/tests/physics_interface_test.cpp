// physics_interface_test.cpp — what any implementation of g1sim/physics.hpp must satisfy, run
// against every backend in kBackends (Bullet; MuJoCo when built). A new engine adds itself to the list.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>

#include "bullet_physics.hpp"
#ifdef G1SIM_HAS_MUJOCO
#include "mujoco/mujoco_physics.hpp"
#endif
#include "g1sim/physics.hpp"
#include "model.hpp"
#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using detail::ModelDesc;

struct Backend {
  const char* name;
  std::function<std::unique_ptr<PhysicsBackend>(const ModelDesc&, const SimConfig&)> make;
};

void PrintTo(const Backend& b, std::ostream* os) { *os << b.name; }

const Backend kBackends[] = {
    {"bullet", [](const ModelDesc& m, const SimConfig& c) { return detail::make_bullet_backend(m, c); }},
#ifdef G1SIM_HAS_MUJOCO
    {"mujoco", [](const ModelDesc& m, const SimConfig& c) { return detail::make_mujoco_backend(m, c); }},
#endif
};

class PhysicsConformance : public testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    cfg_ = test::nominal_config();
    model_ = detail::load_model(default_model_path());
    backend_ = GetParam().make(model_, cfg_);
    world_ = backend_->make_world();
    terrain_.set_kind(unirelo::Terrain::kFlat);
    world_->set_terrain(terrain_);
    world_->set_friction(1.0);
  }
  Eigen::Isometry3d pose(double z, double yaw) const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(0.1, -0.2, z);
    return X;
  }
  SimConfig cfg_;
  ModelDesc model_;
  std::unique_ptr<PhysicsBackend> backend_;
  std::unique_ptr<PhysicsWorld> world_;
  TerrainGeometry terrain_;
};

TEST_P(PhysicsConformance, JointStateRoundTripsExactly) {
  JointArray q = default_pose(), qd{};
  for (int j = 0; j < kNumJoints; ++j) qd[static_cast<std::size_t>(j)] = 0.1 * j - 1.0;
  world_->set_joint_state(q, qd);
  world_->set_joint_velocity(4, 2.5);
  qd[4] = 2.5;
  JointArray q2{}, qd2{};
  world_->joint_state(q2, qd2);
  EXPECT_EQ(q, q2);
  EXPECT_EQ(qd, qd2);
}

TEST_P(PhysicsConformance, BodyKinematicsAgreeWithPosesAndModel) {
  world_->set_joint_state(default_pose(), JointArray{});
  const Eigen::Isometry3d X_WB = pose(2.0, 0.8);
  world_->set_base_pose(X_WB);
  const Eigen::Vector3d v(0.3, -0.1, 0.2), w(0.5, 0.2, -1.0);
  world_->set_base_velocity(v, w);
  BodyStates b;
  world_->read_bodies(b);
  EXPECT_LT((world_->link_pose(0).matrix() - X_WB.matrix()).norm(), 1e-12);
  double mass = 0;
  for (int i = 0; i < kNumBodies; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    EXPECT_LT((b.X_WL[ui].matrix() - world_->link_pose(i).matrix()).norm(), 1e-12) << i;
    EXPECT_LT((b.p_WM[ui] - b.X_WL[ui] * model_.bodies[ui].com).norm(), 1e-12) << i;
    EXPECT_NEAR(b.mass[ui], model_.bodies[ui].mass, 1e-12) << i;
    // Joints at rest: every body moves with the pelvis.
    EXPECT_LT((b.w_WL[ui] - w).norm(), 1e-12) << i;
    EXPECT_LT((b.v_WM[ui] - (v + w.cross(b.p_WM[ui] - b.p_WM[0]))).norm(), 1e-12) << i;
    mass += b.mass[ui];
  }
  EXPECT_NEAR(mass, model_.total_mass, 1e-9);
  world_->set_body_mass(5, 2.0, 1.5);
  world_->read_bodies(b);
  EXPECT_EQ(b.mass[5], 2.0);
}

TEST_P(PhysicsConformance, FreeFallAndExternalWrench) {
  world_->set_joint_state(default_pose(), JointArray{});
  world_->set_base_pose(pose(3.0, 0.4));
  world_->set_base_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  world_->clear_contacts();
  const JointArray zero{};
  for (int k = 0; k < 10; ++k) world_->step(zero, nullptr, 0);
  BodyStates b;
  world_->read_bodies(b);
  const double t = 10 * cfg_.dt;
  for (int i = 0; i < kNumBodies; ++i)
    EXPECT_LT((b.v_WM[static_cast<std::size_t>(i)] - Eigen::Vector3d(0, 0, -9.81 * t)).norm(), 1e-9) << i;
  EXPECT_TRUE(world_->contacts().empty());
  // Momentum balance under a world-frame force on one body: Σ m Δv = (F + M g) dt.
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumBodies; ++i) p0 += b.mass[static_cast<std::size_t>(i)] * b.v_WM[static_cast<std::size_t>(i)];
  Wrench wr;
  wr.force_W = Eigen::Vector3d(40, -30, 100);
  wr.torque_W = Eigen::Vector3d(0, 0, 3);
  world_->step(zero, &wr, 15);
  world_->read_bodies(b);
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumBodies; ++i) p1 += b.mass[static_cast<std::size_t>(i)] * b.v_WM[static_cast<std::size_t>(i)];
  const Eigen::Vector3d expect = (wr.force_W + model_.total_mass * Eigen::Vector3d(0, 0, -9.81)) * cfg_.dt;
  // Not exact: the step integrates the velocities at the old configuration while the momentum is read
  // at the new one (the force sets the joints moving within the step); measured 0.1 %.
  EXPECT_LT((p1 - p0 - expect).norm(), 0.01 * expect.norm());
  // A wrong frame or point of application would be off by O(1): the force alone is 0.25 m/s·kg here.
  EXPECT_GT((p1 - p0).x(), 0.5 * wr.force_W.x() * cfg_.dt);
}

TEST_P(PhysicsConformance, RestingRobotsContactsCarryItsWeight) {
  // Lying on its back, joints limp: after 2 s the terrain carries the weight.
  world_->set_joint_state(default_pose(), JointArray{});
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(-1.5708, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0, 0, 0.2);
  world_->set_base_pose(X);
  world_->set_base_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  world_->clear_contacts();
  const JointArray zero{};
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int k = 0; k < 400; ++k) {
    world_->step(zero, nullptr, 0);
    if (k < 380) continue;
    for (const ContactPoint& c : world_->contacts()) {
      ASSERT_GE(c.body, 0);
      ASSERT_LT(c.body, kNumBodies);
      EXPECT_LT(std::abs(c.p_W.z()), 0.01);
      f += c.f_W / 20;
    }
  }
  const double mg = model_.total_mass * 9.81;
  EXPECT_NEAR(f.z(), mg, 0.05 * mg);
  EXPECT_LT(f.head<2>().norm(), 0.05 * mg);
}

// The engine names every client uses (trainer env.backend, evaluator --sim) are the list's names,
// parsed by physics_from_name and printed by physics_name; anything else is rejected by name.
TEST(PhysicsNames, OneNameSetRoundTrips) {
  for (const Backend& b : kBackends) {
    const Physics p = physics_from_name(b.name);
    EXPECT_STREQ(physics_name(p), b.name);
    EXPECT_TRUE(has_physics(p));
  }
  EXPECT_EQ(physics_from_name("bullet"), Physics::kBullet);
  EXPECT_EQ(physics_from_name("mujoco"), Physics::kMujoco);
  try {
    (void)physics_from_name("g1");  // the trainer's former alias is resolved by its config reader, not here
    FAIL() << "accepted 'g1'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'g1'"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, PhysicsConformance, testing::ValuesIn(kBackends),
                         [](const testing::TestParamInfo<Backend>& i) { return std::string(i.param.name); });

}  // namespace
