// getup_api_test.cpp — the get-up training hooks of VecEnv: the assistive wrench, robot state read /
// reset-to-state, per-env PD gain scale and the privileged (critic) observation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using unirelo::Terrain;

// Actions that hold joint targets q (a = (q − q_default) / action_scale).
std::vector<float> hold(const JointArray& q, int num_envs = 1) {
  const JointArray q0 = default_pose();
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * num_envs));
  for (int i = 0; i < num_envs; ++i)
    for (int j = 0; j < kNumJoints; ++j)
      a[static_cast<std::size_t>(i * kNumJoints + j)] =
          static_cast<float>((q[static_cast<std::size_t>(j)] - q0[static_cast<std::size_t>(j)]) / 0.25);
  return a;
}

int prone_template(const TemplateSet& t) {
  for (int i = 0; i < t.size(); ++i)
    if (t[i].posture == Posture::kProne && t[i].made_on == Terrain::kFlat) return i;
  return 0;
}

bool same_bits(const EnvSignals& a, const EnvSignals& b) {
  return std::memcmp(a.q.data(), b.q.data(), sizeof(double) * kNumJoints) == 0 &&
         std::memcmp(a.qd.data(), b.qd.data(), sizeof(double) * kNumJoints) == 0 &&
         std::memcmp(a.p_WB.data(), b.p_WB.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.v_WR.data(), b.v_WR.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.w_WR.data(), b.w_WR.data(), sizeof(double) * 3) == 0;
}

// A state in mid-air, at rest, far above the ground (no contact for the first control steps).
RobotState airborne(double yaw) {
  RobotState x;
  x.p_WB = Eigen::Vector3d(0.2, -0.1, 3.0);
  x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  x.q = default_pose();
  return x;
}

// --- assistive wrench ------------------------------------------------------------------------------

TEST(G1Assist, UpwardForceOnTheTorsoLiftsAProneRobot) {
  SimConfig c = test::nominal_config();
  c.templates_path = default_templates_path();
  VecEnv env(c);
  ResetSpec spec;
  spec.template_index = prone_template(env.templates());
  env.reset(0, spec);
  const auto a = hold(env.templates()[spec.template_index].q);
  for (int k = 0; k < 10; ++k) env.step(a.data());  // settle into contact
  ASSERT_NE(env.signals(0).contact_mask, 0u);
  const double z0 = env.signals(0).p_WC.z();
  Wrench w;
  w.force_W = Eigen::Vector3d(0, 0, env.signals(0).mass * 9.81 + 150.0);
  for (int k = 0; k < 50; ++k) env.step(a.data(), &w);
  EXPECT_GT(env.signals(0).p_WC.z() - z0, 0.3);
  EXPECT_EQ(env.signals(0).contact_mask, 0u);  // lifted clear of the ground
  EXPECT_EQ(env.blowups(), 0);
}

TEST(G1Assist, ZeroWrenchIsBitIdenticalToNone) {
  SimConfig c;
  c.num_envs = 3;
  c.num_threads = 1;
  c.seed = 5;
  c.log_blowups = false;
  c.dr.push_interval_s = 0.3;
  VecEnv ref(c), env(c);
  std::vector<Wrench> zero(3);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * 3));
  for (int k = 0; k < 40; ++k) {
    for (auto& x : a) x = U(rng);
    ref.step(a.data());
    env.step(a.data(), k % 2 ? zero.data() : nullptr);
  }
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same_bits(ref.signals(i), env.signals(i))) << i;
  EXPECT_EQ(std::memcmp(ref.observations(), env.observations(), sizeof(float) * kObsDim * 3), 0);
}

TEST(G1Assist, ForceIsInWorldFrameAndAcceleratesTheCoM) {
  // Gravity compensated by +z M g, plus a horizontal world-frame force: the whole-body CoM obeys
  // M a_C = F + M g whatever the joints do, so after one control step from rest v_WC = F_xy / M · t.
  for (const double yaw : {0.0, 1.2}) {
    VecEnv env(test::nominal_config());
    env.reset_to_state(0, ResetSpec{}, airborne(yaw), false);
    const double M = env.signals(0).mass;
    Wrench w;
    w.force_W = Eigen::Vector3d(60.0, -25.0, M * 9.81);
    const auto a = hold(default_pose());
    env.step(a.data(), &w);
    const double t = env.config().dt * env.config().decimation;
    const Eigen::Vector3d expect(60.0 / M * t, -25.0 / M * t, 0.0);
    EXPECT_NEAR((env.signals(0).v_WC - expect).norm(), 0, 0.02 * expect.norm()) << "yaw " << yaw;
    EXPECT_EQ(env.signals(0).contact_mask, 0u);
  }
}

TEST(G1Assist, TorqueTurnsTheBodyAboutTheWorldAxis) {
  VecEnv env(test::nominal_config());
  env.reset_to_state(0, ResetSpec{}, airborne(0.7), false);
  Wrench w;
  w.force_W = Eigen::Vector3d(0, 0, env.signals(0).mass * 9.81);
  w.torque_W = Eigen::Vector3d(0, 0, 20.0);
  const auto a = hold(default_pose());
  for (int k = 0; k < 3; ++k) env.step(a.data(), &w);
  const Eigen::Vector3d w_WB = env.signals(0).w_WR;
  EXPECT_GT(w_WB.z(), 0.1);
  EXPECT_LT(w_WB.head<2>().norm(), 0.1 * w_WB.z());
}

TEST(G1Assist, AssistBodyIsSelectableAndCheckedAtConstruction) {
  SimConfig c = test::nominal_config();
  c.assist_body = "pelvis";
  VecEnv env(c);
  env.reset_to_state(0, ResetSpec{}, airborne(0), false);
  Wrench w;
  w.force_W = Eigen::Vector3d(0, 0, env.signals(0).mass * 9.81);
  const auto a = hold(default_pose());
  env.step(a.data(), &w);
  EXPECT_LT(std::abs(env.signals(0).v_WC.z()), 1e-3);
  c.assist_body = "no_such_link";
  EXPECT_THROW(VecEnv bad(c), std::runtime_error);
  Wrench nan;
  nan.force_W.x() = std::nan("");
  EXPECT_THROW(env.step(a.data(), &nan), std::invalid_argument);
}

// --- robot state ---------------------------------------------------------------------------------

TEST(G1State, ResetToStateRoundTrips) {
  SimConfig c;
  c.num_envs = 2;
  c.num_threads = 1;
  c.templates_path = default_templates_path();
  c.log_blowups = false;
  VecEnv env(c);
  ResetSpec spec;
  spec.terrain = Terrain::kSlope10;
  spec.template_index = 3;
  env.reset(0, spec);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints));
  for (int k = 0; k < 15; ++k) {
    for (auto& x : a) x = U(rng);
    env.step(a.data());
  }
  const RobotState x = env.state(0);
  env.reset_to_state(1, spec, x, false);
  const RobotState y = env.state(1);
  // Joint coordinates are Bullet's own: exact. The base is stored at the pelvis COM along its
  // principal axes, so the pelvis pose and origin velocity go through one change of frame each
  // way: equal up to rounding.
  EXPECT_EQ(std::memcmp(x.q.data(), y.q.data(), sizeof(double) * kNumJoints), 0);
  EXPECT_EQ(std::memcmp(x.qd.data(), y.qd.data(), sizeof(double) * kNumJoints), 0);
  EXPECT_LT((x.p_WB - y.p_WB).norm(), 1e-14);
  EXPECT_LT(x.quat_WB.angularDistance(y.quat_WB), 1e-14);
  EXPECT_LT((x.v_WB - y.v_WB).norm(), 1e-13);
  EXPECT_LT((x.w_WB - y.w_WB).norm(), 1e-13);
  EXPECT_EQ(env.signals(1).template_index, -3);
  EXPECT_EQ(env.signals(1).step, 0);
  EXPECT_EQ(env.signals(1).terrain, Terrain::kSlope10);
  // The whole history holds the reset frame.
  const float* o = env.observations() + kObsDim;
  for (int h = 1; h < kHistory; ++h) EXPECT_EQ(std::memcmp(o, o + h * kFrameDim, sizeof(float) * kFrameDim), 0);
}

TEST(G1State, PlaceOnGroundTouchesTheSurfaceAndKeepsTheRest) {
  VecEnv env(test::nominal_config());
  for (const Terrain xi : {Terrain::kFlat, Terrain::kSlope15}) {
    RobotState x = airborne(0.3);
    x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitY())) * x.quat_WB;  // lying
    x.v_WB = Eigen::Vector3d(0.1, 0, 0);
    ResetSpec spec;
    spec.terrain = xi;
    env.reset_to_state(0, spec, x, true);
    const RobotState y = env.state(0);
    EXPECT_NEAR(y.p_WB.x(), x.p_WB.x(), 1e-12);
    EXPECT_NEAR(y.p_WB.y(), x.p_WB.y(), 1e-12);
    EXPECT_LT(y.p_WB.z(), 0.5);
    EXPECT_LT(x.quat_WB.angularDistance(y.quat_WB), 1e-12);
    EXPECT_LT((y.v_WB - x.v_WB).norm(), 1e-12);
    // Lowest point 0.5 mm above the surface: one step later something touches.
    const auto a = hold(x.q);
    env.step(a.data());
    EXPECT_NE(env.signals(0).contact_mask, 0u) << unirelo::terrain_name(xi);
  }
}

TEST(G1State, MidFallStateContinuesTheSameTrajectory) {
  // env 0 drops a prone template from 0.4 m; after 4 control steps (still airborne) env 1 is reset
  // to env 0's state; both then fall and land under the same actions. Not bitwise: the base goes
  // through the pelvis ↔ COM change of frame (rounding, ~1e-16), which the landing amplifies; there
  // is no contact warm start to differ since the state is taken before touchdown.
  SimConfig c = test::nominal_config(2);
  c.templates_path = default_templates_path();
  VecEnv env(c);
  const int t = prone_template(env.templates());
  env.reset_from_template(0, ResetSpec{}, env.templates()[t], 0.4);
  auto a = hold(env.templates()[t].q, 2);
  for (int j = 0; j < kNumJoints; ++j) a[static_cast<std::size_t>(j)] += 0.3f * std::sin(0.7f * j);
  std::copy(a.begin(), a.begin() + kNumJoints, a.begin() + kNumJoints);
  for (int k = 0; k < 4; ++k) env.step(a.data());
  ASSERT_EQ(env.signals(0).contact_mask, 0u);
  env.reset_to_state(1, ResetSpec{}, env.state(0), false);
  double max_dq = 0, max_dp = 0;
  for (int k = 0; k < 40; ++k) {
    env.step(a.data());
    for (int j = 0; j < kNumJoints; ++j)
      max_dq = std::max(max_dq, std::abs(env.signals(0).q[static_cast<std::size_t>(j)] - env.signals(1).q[static_cast<std::size_t>(j)]));
    max_dp = std::max(max_dp, (env.signals(0).p_WB - env.signals(1).p_WB).norm());
  }
  EXPECT_NE(env.signals(0).contact_mask, 0u);  // it did land
  std::printf("after 40 steps: max |dq| %.3g rad, max |dp_WB| %.3g m\n", max_dq, max_dp);
  EXPECT_LT(max_dq, 1e-6);
  EXPECT_LT(max_dp, 1e-6);
}

TEST(G1State, AJointFarPastItsLimitOrRunningAwayIsABlowUp) {
  SimConfig c = test::nominal_config(2);
  VecEnv env(c);
  const auto wrist = static_cast<std::size_t>(kNumJoints - 1);  // right wrist yaw, limit ±1.614 rad
  RobotState x = airborne(0);
  x.p_WB.z() = 0.9;
  env.reset_to_state(0, ResetSpec{}, x, true);
  RobotState past = x;
  past.q[wrist] = 1.62 + 3.0;  // 3 rad beyond the limit: the limit constraint cannot undo it in one step
  env.reset_to_state(1, ResetSpec{}, past, true);
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints), 0.f);
  env.step(a.data());
  EXPECT_FALSE(env.blew_up(0));
  EXPECT_TRUE(env.blew_up(1));
  EXPECT_EQ(env.blowups(), 1);
  // The speed bound. First the speeds one step produces in a nominal env (no bound in reach):
  // still, and with a sharp step of the left knee's target (+1 rad).
  std::vector<float> kick(a.size(), 0.f);
  kick[static_cast<std::size_t>(kNumJoints) + 3] = 4.f;  // env 1, joint 3 = left knee
  auto max_speed = [](const RobotState& s) {
    double m = 0;
    for (double v : s.qd) m = std::max(m, std::abs(v));
    return m;
  };
  VecEnv probe(test::nominal_config(2));
  probe.reset_to_state(0, ResetSpec{}, x, true);
  probe.reset_to_state(1, ResetSpec{}, x, true);
  probe.step(kick.data());
  const double still = max_speed(probe.state(0)), kicked = max_speed(probe.state(1));
  ASSERT_GT(kicked, 2 * still + 0.2);
  // A bound between the two makes exactly the kicked env a blow-up.
  SimConfig slow = test::nominal_config(2);
  slow.blowup_joint_speed = 0.5 * (still + kicked);
  VecEnv env2(slow);
  env2.reset_to_state(0, ResetSpec{}, x, true);
  env2.reset_to_state(1, ResetSpec{}, x, true);
  env2.step(kick.data());
  EXPECT_FALSE(env2.blew_up(0));
  EXPECT_TRUE(env2.blew_up(1));
  SimConfig bad = test::nominal_config();
  bad.blowup_joint_excess = 0;
  EXPECT_THROW(VecEnv{bad}, std::invalid_argument);
}

TEST(G1State, RejectsBadInput) {
  VecEnv env(test::nominal_config());
  RobotState x = airborne(0);
  EXPECT_THROW(env.reset_to_state(1, ResetSpec{}, x, false), std::invalid_argument);
  x.qd[4] = std::nan("");
  EXPECT_THROW(env.reset_to_state(0, ResetSpec{}, x, false), std::invalid_argument);
}

// --- gain scale ------------------------------------------------------------------------------------

TEST(G1Gains, ScaleOneIsBitIdentical) {
  SimConfig c = test::nominal_config();
  VecEnv ref(c), env(c);
  env.set_gain_scale(0, 1.0, 1.0);
  std::vector<float> a(kNumJoints);
  for (int k = 0; k < 30; ++k) {
    test::balance_action(ref.signals(0), Terrain::kFlat, a.data());
    ref.step(a.data());
    env.step(a.data());
  }
  EXPECT_TRUE(same_bits(ref.signals(0), env.signals(0)));
}

TEST(G1Gains, DoubleKpHalvesTheKneeSagAndPersistsAcrossResets) {
  // Lying on the back with the thighs raised (hip pitch −90°) and the knees bent 1 rad, each knee
  // holds its shank against gravity: the steady-state PD error q* − q is τ_gravity / kp.
  auto sag = [](double kp_scale) {
    VecEnv env(test::nominal_config());
    env.set_gain_scale(0, kp_scale, 1.0);
    RobotState x;
    x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-1.5708, Eigen::Vector3d::UnitY()));  // chest up
    x.q = default_pose();
    for (int side = 0; side < 2; ++side) {
      x.q[static_cast<std::size_t>(6 * side)] = -1.5708;     // hip pitch
      x.q[static_cast<std::size_t>(6 * side + 3)] = 1.0;     // knee
    }
    env.reset(0, ResetSpec{});
    env.reset_to_state(0, ResetSpec{}, x, true);  // the scale is kept across resets
    const auto a = hold(x.q);
    double e = 0;
    for (int k = 0; k < 75; ++k) {
      env.step(a.data());
      const auto& s = env.signals(0);
      if (k >= 50) e += 0.5 * (s.q_target[3] - s.q[3] + s.q_target[9] - s.q[9]) / 25;
    }
    return e;
  };
  const double e1 = sag(1.0), e2 = sag(2.0);
  std::printf("knee sag: %.5f rad at 1x kp, %.5f rad at 2x kp\n", e1, e2);
  EXPECT_GT(std::abs(e1), 0.005);
  EXPECT_NEAR(e2 / e1, 0.5, 0.1);
}

// --- critic observation ----------------------------------------------------------------------------

TEST(G1Critic, ActorRowsThenPrivilegedBlockFromTheSignals) {
  SimConfig c;
  c.num_envs = 2;
  c.num_threads = 1;
  c.templates_path = default_templates_path();
  c.log_blowups = false;
  VecEnv env(c);
  ResetSpec spec;
  spec.terrain = Terrain::kSlope15;
  spec.template_index = 1;
  env.reset(1, spec);
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints), 0.1f);
  for (int k = 0; k < 12; ++k) env.step(a.data());
  const float* crit = env.critic_observations();
  for (int i = 0; i < 2; ++i) {
    const float* col = crit + i * kCriticObsDim;
    EXPECT_EQ(std::memcmp(col, env.observations() + i * kObsDim, sizeof(float) * kObsDim), 0);
    const float* p = col + kObsDim;
    const auto& s = env.signals(i);
    const Eigen::Matrix3d R = s.quat_WB.toRotationMatrix();
    auto near3 = [&](int off, const Eigen::Vector3d& v, const char* what) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[off + k], v[k], 1e-5 * (1 + std::abs(v[k]))) << what << k;
    };
    EXPECT_FLOAT_EQ(p[kPrivH], static_cast<float>(s.h));
    EXPECT_FLOAT_EQ(p[kPrivO], static_cast<float>(s.o));
    near3(kPrivVb, R.transpose() * s.v_WR, "v_b");
    near3(kPrivWb, R.transpose() * s.w_WR, "w_b");
    near3(kPrivGb, R.transpose() * Eigen::Vector3d(0, 0, -1), "g_b");
    near3(kPrivCom, R.transpose() * (s.p_WC - s.p_WB), "com");
    near3(kPrivComVel, R.transpose() * s.v_WC, "com vel");
    near3(kPrivNormal, R.transpose() * s.n_W, "n_b");
    double total = 0;
    for (int k = 0; k < kNumSites; ++k) {
      EXPECT_EQ(p[kPrivContact + k], s.site_contact[static_cast<std::size_t>(k)] ? 1.f : 0.f);
      EXPECT_NEAR(p[kPrivForce + k], s.n_W.dot(s.f_WS[static_cast<std::size_t>(k)]) / (s.mass * 9.81), 1e-5);
      total += p[kPrivForce + k];
    }
    EXPECT_FLOAT_EQ(p[kPrivFriction], static_cast<float>(s.friction));
    EXPECT_GT(total, 0.3);  // lying on the ground: the sites carry a good part of the weight
  }
  // Refreshed after a step.
  env.step(a.data());
  EXPECT_FLOAT_EQ(env.critic_observations()[kObsDim + kPrivH], static_cast<float>(env.signals(0).h));
  static_assert(kPrivFriction + 1 == kPrivilegedDim, "privileged block layout");
  static_assert(kPrivForce == kPrivContact + kNumSites && kPrivFriction == kPrivForce + kNumSites, "site blocks");
}

}  // namespace
