// parity_test.cpp — Bullet and MuJoCo under the same G1 task: the same kinematics, signals and
// observations at the same state (pure kinematics: 1e-9), MuJoCo's heightfield where the task's
// terrain model says the gravel is, the same contacts and weight at rest, and similar passive falls.
// Measured gaps are printed (docs/integration.md quotes them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "g1sim/g1sim.hpp"
#include "g1sim/physics.hpp"
#include "model.hpp"
#include "mujoco/mujoco_physics.hpp"
#include "sim_test_util.hpp"

namespace {

using namespace g1sim;

SimConfig config(Physics p) {
  SimConfig c = test::nominal_config(1);
  c.physics = p;
  c.templates_path = default_templates_path();
  return c;
}

RobotState random_state(std::mt19937_64& rng, double z) {
  std::uniform_real_distribution<double> U(-1, 1);
  RobotState x;
  x.p_WB = Eigen::Vector3d(0.3 * U(rng), 0.3 * U(rng), z);
  x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.6 * U(rng), Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(0.6 * U(rng), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(3.0 * U(rng), Eigen::Vector3d::UnitZ()));
  x.v_WB = Eigen::Vector3d(U(rng), U(rng), U(rng));
  x.w_WB = Eigen::Vector3d(U(rng), U(rng), U(rng));
  const JointArray q0 = default_pose();
  for (int j = 0; j < kNumJoints; ++j) {
    x.q[static_cast<std::size_t>(j)] = q0[static_cast<std::size_t>(j)] + 0.3 * U(rng);
    x.qd[static_cast<std::size_t>(j)] = 2.0 * U(rng);
  }
  return x;
}

TEST(MujocoParity, SameStateGivesTheSameKinematicSignalsAndObservations) {
  VecEnv bt(config(Physics::kBullet)), mj(config(Physics::kMujoco));
  std::mt19937_64 rng(5);
  double worst = 0, worst_obs = 0;
  for (auto xi : {unirelo::Terrain::kFlat, unirelo::Terrain::kGravel, unirelo::Terrain::kSlope10, unirelo::Terrain::kSlope15}) {
    for (int k = 0; k < 4; ++k) {
      const RobotState x = random_state(rng, 1.2);  // in the air: no contact, pure kinematics
      ResetSpec spec;
      spec.terrain = xi;
      spec.seed = 17 + static_cast<std::uint64_t>(k);
      bt.reset_to_state(0, spec, x, false);
      mj.reset_to_state(0, spec, x, false);
      const EnvSignals &a = bt.signals(0), &b = mj.signals(0);
      auto gap = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
        const double d = (p - q).norm();
        worst = std::max(worst, d);
        return d;
      };
      EXPECT_LT(gap(a.p_WC, b.p_WC), 1e-9) << "CoM";
      EXPECT_LT(gap(a.v_WC, b.v_WC), 1e-9) << "CoM velocity";
      EXPECT_LT(gap(a.v_WR, b.v_WR), 1e-9) << "pelvis velocity";
      EXPECT_LT(gap(a.w_WR, b.w_WR), 1e-9) << "pelvis angular velocity";
      ASSERT_EQ(a.num_corners, b.num_corners);
      for (int c = 0; c < a.num_corners; ++c)
        EXPECT_LT(gap(a.p_WFc[static_cast<std::size_t>(c)], b.p_WFc[static_cast<std::size_t>(c)]), 1e-9) << "corner " << c;
      for (int f = 0; f < 2; ++f) EXPECT_LT(gap(a.v_WF[static_cast<std::size_t>(f)], b.v_WF[static_cast<std::size_t>(f)]), 1e-9);
      EXPECT_NEAR(a.h, b.h, 1e-9);
      EXPECT_NEAR(a.o, b.o, 1e-9);
      EXPECT_NEAR(a.terrain_height_under_base, b.terrain_height_under_base, 1e-12);
      EXPECT_LT(gap(a.n_W, b.n_W), 1e-12);
      for (int r = 0; r < kObsDim; ++r) {
        const double d = std::abs(double(bt.observations()[r]) - double(mj.observations()[r]));
        worst_obs = std::max(worst_obs, d);
        ASSERT_LE(d, 1e-6 * (1 + std::abs(bt.observations()[r]))) << "observation row " << r;
      }
    }
  }
  std::printf("[parity] largest kinematic gap %.3g m (m/s), largest observation gap %.3g\n", worst, worst_obs);
}

// MuJoCo copies the gravel heights into its heightfield (turned 90° so both engines split the cells
// along the same diagonal): a lying robot's loaded contact points must sit on TerrainGeometry's
// surface, at the same offset as on the plane (soft contacts, point midway through the overlap).
struct ContactOffsets {
  int n = 0;
  double mean = 0, worst_dev = 0, worst_transposed = 0;
};

ContactOffsets lying_contact_offsets(unirelo::Terrain xi) {
  const SimConfig cfg = config(Physics::kMujoco);
  const auto model = detail::load_model(default_model_path());
  auto backend = detail::make_mujoco_backend(model, cfg);
  auto world = backend->make_world();
  TerrainGeometry terrain(cfg.dr.gravel_amplitude), transposed(cfg.dr.gravel_amplitude);
  terrain.set_kind(xi);
  transposed.set_kind(xi);
  world->set_terrain(terrain);
  if (xi == unirelo::Terrain::kGravel) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(-cfg.dr.gravel_amplitude, cfg.dr.gravel_amplitude);
    for (auto& h : terrain.heights()) h = U(rng);
    world->terrain_heights_changed(terrain);
    // the x/y mix-up the 90° turn must avoid, as the control
    constexpr int N = TerrainGeometry::kGridN;
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c)
        transposed.heights()[static_cast<std::size_t>(r * N + c)] = terrain.heights()[static_cast<std::size_t>(c * N + r)];
  }
  world->set_friction(1.0);
  world->set_joint_state(default_pose(), JointArray{});
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(1.5708, Eigen::Vector3d::UnitY()).toRotationMatrix();  // prone
  X.translation() = Eigen::Vector3d(0.37, -0.21, 0.25);
  world->set_base_pose(X);
  world->set_base_velocity(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const JointArray zero{};
  std::vector<double> d;
  ContactOffsets out;
  for (int k = 0; k < 300; ++k) {
    world->step(zero, nullptr, 0);
    if (k < 280) continue;
    for (const ContactPoint& c : world->contacts()) {
      if (c.f_W.z() < 1.0) continue;  // loaded contacts only
      d.push_back(c.p_W.z() - terrain.height(c.p_W.x(), c.p_W.y()));
      out.worst_transposed = std::max(out.worst_transposed, std::abs(c.p_W.z() - transposed.height(c.p_W.x(), c.p_W.y())));
    }
  }
  out.n = static_cast<int>(d.size());
  for (double x : d) out.mean += x / std::max<double>(1, out.n);
  for (double x : d) out.worst_dev = std::max(out.worst_dev, std::abs(x - out.mean));
  return out;
}

TEST(MujocoParity, HeightfieldContactsLieOnTheTaskTerrain) {
  const ContactOffsets plane = lying_contact_offsets(unirelo::Terrain::kFlat);
  const ContactOffsets gravel = lying_contact_offsets(unirelo::Terrain::kGravel);
  std::printf("[parity] loaded contact points, z minus terrain height: plane %d points mean %.4f m (spread %.4f); "
              "gravel %d points mean %.4f m (spread %.4f; against the transposed field up to %.4f m)\n",
              plane.n, plane.mean, plane.worst_dev, gravel.n, gravel.mean, gravel.worst_dev, gravel.worst_transposed);
  ASSERT_GT(plane.n, 10);
  ASSERT_GT(gravel.n, 10);
  // The robot rests on the gravel as on the plane: same offset within 1.5 mm, each point within
  // 3 mm of it; a mirrored or transposed field is off by up to the 4 cm peak-to-peak of the gravel.
  EXPECT_NEAR(gravel.mean, plane.mean, 0.0015);
  EXPECT_LT(gravel.worst_dev, 0.003);
  EXPECT_GT(gravel.worst_transposed, 0.01);
}

// Limp robots from each template, released at rest on flat ground: after 2 s both engines carry the
// weight through nearly the same bodies.
TEST(MujocoParity, RestingFromTemplatesSameContactsAndWeight) {
  VecEnv bt(config(Physics::kBullet)), mj(config(Physics::kMujoco));
  ASSERT_GT(bt.templates().size(), 0);
  std::vector<double> acts(kNumJoints, 0.0);
  double worst_share = 1, worst_force = 0;
  for (int t = 0; t < bt.templates().size(); ++t) {
    ResetSpec spec;
    spec.template_index = t;
    bt.reset(0, spec);
    mj.reset(0, spec);
    bt.set_gain_scale(0, 0.0, 0.0);
    mj.set_gain_scale(0, 0.0, 0.0);
    for (int k = 0; k < 100; ++k) {
      bt.step(acts.data(), nullptr);
      mj.step(acts.data(), nullptr);
    }
    const std::uint32_t a = bt.signals(0).contact_mask, b = mj.signals(0).contact_mask;
    const int both = __builtin_popcount(a & b), either = __builtin_popcount(a | b);
    double fa = 0, fb = 0;
    for (int s = 0; s < kNumSites; ++s) {
      fa += bt.signals(0).f_WS[static_cast<std::size_t>(s)].z();
      fb += mj.signals(0).f_WS[static_cast<std::size_t>(s)].z();
    }
    const double mg = bt.signals(0).mass * 9.81;
    worst_share = std::min(worst_share, static_cast<double>(both) / either);
    worst_force = std::max({worst_force, std::abs(fa / mg - 1), std::abs(fb / mg - 1)});
    EXPECT_GE(static_cast<double>(both) / either, 0.6) << "template " << t;
    EXPECT_NEAR(fa / mg, 1.0, 0.02) << "template " << t;  // at rest the sites carry the weight
    EXPECT_NEAR(fb / mg, 1.0, 0.02) << "template " << t;
  }
  std::printf("[parity] %d limp settles: smallest share of contact bodies in common %.2f; largest |site normal force / mg - 1| %.4f\n",
              bt.templates().size(), worst_share, worst_force);
  bt.set_gain_scale(0, 1.0, 1.0);
  mj.set_gain_scale(0, 1.0, 1.0);
}

// A passive drop: each template lifted 0.3 m and released while the PD holds the template's joint
// angles; after 2 s the two engines' poses agree within the stated tolerances.
TEST(MujocoParity, PassiveDropFromEachTemplateEndsInASimilarPose) {
  VecEnv bt(config(Physics::kBullet)), mj(config(Physics::kMujoco));
  std::vector<double> hold(kNumJoints, 0.0);
  double worst_h = 0, worst_ang = 0, worst_q = 0;
  for (int t = 0; t < bt.templates().size(); ++t) {
    ResetSpec spec;
    spec.template_index = t;
    bt.reset(0, spec);
    RobotState x = bt.state(0);
    x.p_WB.z() += 0.3;
    x.v_WB.setZero();
    x.w_WB.setZero();
    for (auto& v : x.qd) v = 0;
    bt.reset_to_state(0, spec, x, false);
    mj.reset_to_state(0, spec, x, false);
    const JointArray q0 = default_pose();
    const double bt_scale = config(Physics::kBullet).action_scale;
    for (int j = 0; j < kNumJoints; ++j)  // actions that hold the template's joint angles
      hold[static_cast<std::size_t>(j)] = (x.q[static_cast<std::size_t>(j)] - q0[static_cast<std::size_t>(j)]) / bt_scale;
    for (int k = 0; k < 100; ++k) {
      bt.step(hold.data(), nullptr);
      mj.step(hold.data(), nullptr);
    }
    const RobotState a = bt.state(0), b = mj.state(0);
    const double dh = std::abs(a.p_WB.z() - b.p_WB.z());
    const double ang = a.quat_WB.angularDistance(b.quat_WB);
    double dq = 0;
    for (int j = 0; j < kNumJoints; ++j) dq += std::pow(a.q[static_cast<std::size_t>(j)] - b.q[static_cast<std::size_t>(j)], 2);
    dq = std::sqrt(dq / kNumJoints);
    worst_h = std::max(worst_h, dh);
    worst_ang = std::max(worst_ang, ang);
    worst_q = std::max(worst_q, dq);
    EXPECT_LT(dh, 0.05) << "template " << t;
    EXPECT_LT(ang, 20 * M_PI / 180) << "template " << t;
    EXPECT_LT(dq, 0.15) << "template " << t;
  }
  std::printf("[parity] passive drops: worst |dh| %.3f m, orientation %.1f deg, joint RMS %.3f rad\n", worst_h,
              worst_ang * 180 / M_PI, worst_q);
}

}  // namespace
