// slope_scale_test.cpp — SimConfig::slope_scale (a slope curriculum aid): the slopes are built at that
// share of their angle in the surface, the normal, the standing pose and both engines' planes; 1 is
// the default bit for bit; bad values are refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "g1sim/g1sim.hpp"

namespace {

using namespace g1sim;

SimConfig scaled(double scale, Physics physics = Physics::kBullet) {
  SimConfig c;
  c.num_envs = 1;
  c.num_threads = 1;
  c.seed = 3;
  c.log_blowups = false;
  c.dr.enabled = false;
  c.physics = physics;
  c.slope_scale = scale;
  return c;
}

TEST(SlopeScale, TheSurfaceNormalAndPoseAreThoseOfTheScaledAngle) {
  const double kDeg = M_PI / 180.0;
  for (const auto& [xi, deg] : {std::pair{unirelo::Terrain::kSlope10, 10.0}, std::pair{unirelo::Terrain::kSlope15, 15.0}}) {
    VecEnv env(scaled(0.4));
    ResetSpec spec;
    spec.terrain = xi;
    env.reset(0, spec);
    const double th = 0.4 * deg * kDeg;  // 4° and 6°
    EXPECT_NEAR(env.terrain_height(0, 1.0, 0.3), std::tan(th), 1e-12);
    const Eigen::Vector3d n = env.terrain_normal(0, 0.2, -0.1);
    EXPECT_NEAR(n.x(), -std::sin(th), 1e-12);
    EXPECT_NEAR(n.z(), std::cos(th), 1e-12);
    EXPECT_NEAR((env.signals(0).n_W - n).norm(), 0.0, 1e-12);
    // the standing pose's ankles pitch by the scaled angle (toe up on the uphill)
    const JointArray q = env.signals(0).q_target;
    EXPECT_NEAR(q[4], default_pose()[4] - th, 1e-12);
    const Eigen::Quaterniond R(slope_rotation(xi, 0.4));
    EXPECT_NEAR((R.toRotationMatrix().col(2) - n).norm(), 0.0, 1e-12);
    // it stands on the gentler slope: 1 s of zero actions keeps it upright and on its feet
    std::vector<float> a(kNumJoints, 0.f);
    for (int k = 0; k < 50; ++k) env.step(a.data());
    EXPECT_FALSE(env.signals(0).fallen);
    EXPECT_GT(env.signals(0).h, 0.6);
    EXPECT_EQ(env.signals(0).terrain, xi);  // the class (and the signals' label) stays
  }
}

TEST(SlopeScale, OneIsTheDefaultBitForBit) {
  SimConfig a = scaled(1.0), b = scaled(1.0);
  b.slope_scale = SimConfig{}.slope_scale;
  VecEnv ea(a), eb(b);
  ResetSpec spec;
  spec.terrain = unirelo::Terrain::kSlope15;
  ea.reset(0, spec);
  eb.reset(0, spec);
  std::vector<float> act(kNumJoints, 0.1f);
  for (int k = 0; k < 20; ++k) {
    ea.step(act.data());
    eb.step(act.data());
  }
  EXPECT_EQ(std::memcmp(ea.observations(), eb.observations(), sizeof(float) * kObsDim), 0);
  EXPECT_NEAR(ea.terrain_height(0, 1.0, 0.0), std::tan(15.0 * M_PI / 180.0), 1e-12);
}

TEST(SlopeScale, MujocoBuildsTheSameScaledPlane) {
  if (!has_physics(Physics::kMujoco)) GTEST_SKIP() << "this build has no MuJoCo";
  VecEnv bullet(scaled(0.5)), mujoco(scaled(0.5, Physics::kMujoco));
  ResetSpec spec;
  spec.terrain = unirelo::Terrain::kSlope10;
  bullet.reset(0, spec);
  mujoco.reset(0, spec);
  EXPECT_NEAR((bullet.signals(0).n_W - mujoco.signals(0).n_W).norm(), 0.0, 1e-12);
  std::vector<float> a(kNumJoints, 0.f);
  for (int k = 0; k < 25; ++k) {
    bullet.step(a.data());
    mujoco.step(a.data());
  }
  // both keep the robot standing on the 5° plane (the pelvis height above the surface agrees to cm)
  EXPECT_FALSE(mujoco.signals(0).fallen);
  EXPECT_NEAR(bullet.signals(0).h, mujoco.signals(0).h, 0.03);
}

TEST(SlopeScale, ValuesOutsideZeroToOneAreRefusedByName) {
  for (double s : {0.0, -0.5, 1.5, std::nan("")}) {
    try {
      VecEnv env(scaled(s));
      ADD_FAILURE() << "slope_scale " << s << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("slope_scale"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
