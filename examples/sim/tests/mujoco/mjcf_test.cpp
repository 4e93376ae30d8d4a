// mjcf_test.cpp — the MJCF writer: the committed model file is the writer's current output, it
// compiles in MuJoCo on its own, and the compiled model is the URDF's robot (masses, COMs, joint
// frames, limits, armature, geoms).
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "g1sim/g1sim.hpp"
#include "g1sim/physics.hpp"
#include "mujoco/mjcf.hpp"
#include "model.hpp"

namespace {

using namespace g1sim;

std::string committed_path() {
  std::string p = default_model_path();
  return p.substr(0, p.find_last_of('/')) + "/g1_29dof.mjcf.xml";
}

TEST(Mjcf, CommittedFileIsTheWritersOutput) {
  std::ifstream f(committed_path());
  ASSERT_TRUE(f) << committed_path() << " is missing: run g1_make_mjcf --out " << committed_path();
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string now = detail::make_g1_mjcf(detail::load_model(default_model_path()), SimConfig{});
  EXPECT_EQ(ss.str(), now) << "regenerate with: g1_make_mjcf --out " << committed_path();
}

TEST(Mjcf, CompiledModelIsTheUrdfRobot) {
  char err[1000] = "";
  mjModel* m = mj_loadXML(committed_path().c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  const auto model = detail::load_model(default_model_path());
  const SimConfig cfg;
  EXPECT_EQ(m->nq, 7 + kNumJoints);
  EXPECT_EQ(m->nv, 6 + kNumJoints);
  double total = 0;
  int geoms = 0;
  for (int i = 0; i < kNumBodies; ++i) {
    const auto& b = model.bodies[static_cast<std::size_t>(i)];
    const int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
    ASSERT_GE(id, 1) << b.name;
    EXPECT_DOUBLE_EQ(m->body_mass[id], b.mass) << b.name;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->body_ipos[3 * id + k], b.com[k], 1e-15) << b.name;
    // principal moments: the eigenvalues of the URDF tensor
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia);
    Eigen::Vector3d mj(m->body_inertia[3 * id], m->body_inertia[3 * id + 1], m->body_inertia[3 * id + 2]);
    std::sort(mj.data(), mj.data() + 3);
    EXPECT_LT((mj - es.eigenvalues()).norm(), 1e-12 * (1 + es.eigenvalues().norm())) << b.name;
    total += m->body_mass[id];
    geoms += static_cast<int>(b.shapes.size());
    if (i == 0) continue;
    const int j = mj_name2id(m, mjOBJ_JOINT, b.joint_name.c_str());
    ASSERT_GE(j, 0) << b.joint_name;
    EXPECT_EQ(m->jnt_bodyid[j], id);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], b.lower);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], b.upper);
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_DOUBLE_EQ(m->dof_armature[m->jnt_dofadr[j]], effective_armature(cfg, i - 1));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(m->jnt_axis[3 * j + k], b.axis[k], 1e-15);
      EXPECT_NEAR(m->body_pos[3 * id + k], b.X_PL.translation()[k], 1e-15);
    }
  }
  EXPECT_NEAR(total, model.total_mass, 1e-9);
  EXPECT_EQ(m->ngeom, geoms + 3);  // + plane, heightfield, apron
  // Every robot geom detects contacts at the interface's distance (margin) and only penetrating
  // ones carry force (gap = margin): 5 mm, the same number Bullet filters its manifold points by.
  int robot_geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_contype[g] != 1) continue;
    ++robot_geoms;
    EXPECT_EQ(m->geom_margin[g], 0.005) << g;
    EXPECT_EQ(m->geom_gap[g], 0.005) << g;
  }
  EXPECT_EQ(robot_geoms, geoms);
  EXPECT_EQ(kContactDistance, 0.005);
  EXPECT_DOUBLE_EQ(m->opt.timestep, cfg.dt);
  mj_deleteModel(m);
}

TEST(Mjcf, BadModelIsRejectedWithANamedBody) {
  auto model = detail::load_model(default_model_path());
  model.bodies[3].parent = 7;  // a child before its parent
  try {
    (void)detail::make_g1_mjcf(model, SimConfig{});
    FAIL() << "accepted a body listed before its parent";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(model.bodies[3].name), std::string::npos) << e.what();
  }
}

}  // namespace

#include "mujoco/mujoco_physics.hpp"

namespace {

// MuJoCo resets a world whose state went non-finite and counts a warning; the backend reports that
// step as diverged (the task then ends the episode as a blow-up), and only that step.
TEST(MujocoWorld, NonFiniteStateIsReportedAsDiverged) {
  std::remove("MUJOCO_LOG.TXT");  // the check below is about this test's warnings
  const g1sim::SimConfig cfg;
  const auto model = g1sim::detail::load_model(g1sim::default_model_path());
  auto backend = g1sim::detail::make_mujoco_backend(model, cfg);
  auto world = backend->make_world();
  g1sim::TerrainGeometry terrain;
  terrain.set_kind(unirelo::Terrain::kFlat);
  world->set_terrain(terrain);
  world->set_friction(1.0);
  g1sim::JointArray q = g1sim::default_pose(), qd{};
  world->set_joint_state(q, qd);
  const g1sim::JointArray zero{};
  world->step(zero, nullptr, 0);
  EXPECT_FALSE(world->diverged());
  qd[3] = std::nan("");
  world->set_joint_state(q, qd);
  world->step(zero, nullptr, 0);
  EXPECT_TRUE(world->diverged());
  world->step(zero, nullptr, 0);  // MuJoCo reset the world: the next step is ordinary again
  EXPECT_FALSE(world->diverged());
  g1sim::JointArray q2{}, qd2{};
  world->joint_state(q2, qd2);
  for (double v : qd2) EXPECT_TRUE(std::isfinite(v));
  EXPECT_FALSE(std::ifstream("MUJOCO_LOG.TXT").good()) << "MuJoCo's default warning hook wrote its log file";
}

}  // namespace
