// The AMP observation z: a standing pose by hand, heading-frame invariances, slopes, degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>

#include "motion/amp_obs.hpp"
#include "motion_test_util.hpp"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using L = motion::AmpObsLayout;

struct MotionPose {
  std::array<double, motion::kNumJoints> q{};
  std::array<double, motion::kNumJoints> qd{};
  motion::AmpFrame frame() const {
    motion::AmpFrame f;
    f.q = q.data();
    f.qd = qd.data();
    return f;
  }
};

std::array<double, motion::kAmpObsDim> motion_z(const motion::AmpObservation& obs, const motion::AmpFrame& f) {
  std::array<double, motion::kAmpObsDim> z{};
  auto ws = obs.kinematics().make_result();
  obs.compute(f, ws, z.data());
  return z;
}

TEST(MotionAmpObs, LayoutCoversTheVectorWithoutGaps) {
  static_assert(L::kJointVel == L::kJointPos + motion::kNumJoints);
  static_assert(L::kHeight == L::kJointVel + motion::kNumJoints);
  static_assert(L::kLinVelH == L::kHeight + 1 && L::kAngVelH == L::kLinVelH + 3 && L::kGravityB == L::kAngVelH + 3);
  static_assert(L::kKeyBodies == L::kGravityB + 3 && L::kDim == L::kKeyBodies + 3 * motion::kNumKeyBodies);
  EXPECT_EQ(motion::kAmpObsDim, 83);
}

TEST(MotionAmpObs, FeatureNamesFollowTheLayout) {
  EXPECT_EQ(motion::amp_feature_name(0), "q.left_hip_pitch");
  EXPECT_EQ(motion::amp_feature_name(26), "q.right_wrist_roll");         // motor 26
  EXPECT_EQ(motion::amp_feature_name(29 + 12), "qd.waist_yaw");          // kJointVel + motor 12
  EXPECT_EQ(motion::amp_feature_name(58), "height");
  EXPECT_EQ(motion::amp_feature_name(61), "v_H.z");
  EXPECT_EQ(motion::amp_feature_name(62), "w_H.x");
  EXPECT_EQ(motion::amp_feature_name(67), "g_B.z");
  EXPECT_EQ(motion::amp_feature_name(68 + 3 * 3 + 2), "key.right_foot.z");  // fourth key body
  EXPECT_EQ(motion::amp_feature_name(82), "key.head.z");
  EXPECT_EQ(motion::amp_feature_name(83), "f83");
  EXPECT_EQ(motion::amp_feature_name(-1), "f-1");
  std::set<std::string> all;  // one name per feature
  for (int d = 0; d < motion::kAmpObsDim; ++d) all.insert(motion::amp_feature_name(d));
  EXPECT_EQ(all.size(), static_cast<std::size_t>(motion::kAmpObsDim));
}

TEST(MotionAmpObs, StandingPoseByHand) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  MotionPose pose;
  for (int j = 0; j < motion::kNumJoints; ++j) pose.qd[static_cast<size_t>(j)] = 0.01 * j;
  motion::AmpFrame f = pose.frame();
  f.p_WR = Vector3d(0.4, -1.0, 0.793);  // MJCF start height: q = 0 stands on the foot spheres.
  const auto z = motion_z(obs, f);
  EXPECT_NEAR(z[L::kHeight], 0.793, 1e-12);
  EXPECT_NEAR(z[L::kGravityB + 0], 0.0, 1e-12);
  EXPECT_NEAR(z[L::kGravityB + 1], 0.0, 1e-12);
  EXPECT_NEAR(z[L::kGravityB + 2], -1.0, 1e-12);
  for (int a = 0; a < 6; ++a) EXPECT_EQ(z[static_cast<size_t>(L::kLinVelH + a)], 0.0);
  for (int j = 0; j < motion::kNumJoints; ++j) {
    EXPECT_EQ(z[static_cast<size_t>(L::kJointPos + j)], 0.0);
    EXPECT_DOUBLE_EQ(z[static_cast<size_t>(L::kJointVel + j)], 0.01 * j);
  }
  // Feet (key bodies 2, 3): sole centre = ankle_roll origin + (0.035, 0, −0.035). From checks_q0's
  // foot sphere centres (heel x −0.05 → origin x 0; y midway 0.1185; z 0.006136 + 0.03 − 0.035 =
  // the sphere bottom 0.001136) minus the pelvis position (0, 0, 0.793).
  EXPECT_NEAR(z[L::kKeyBodies + 6], 0.035, 2e-4);
  EXPECT_NEAR(z[L::kKeyBodies + 7], 0.1185, 2e-4);
  EXPECT_NEAR(z[L::kKeyBodies + 8], 0.001136 - 0.793, 2e-4);
  EXPECT_NEAR(z[L::kKeyBodies + 9], 0.035, 2e-4);
  EXPECT_NEAR(z[L::kKeyBodies + 10], -0.1185, 2e-4);
  EXPECT_NEAR(z[L::kKeyBodies + 11], 0.001136 - 0.793, 2e-4);
  // Left hand (wrist_yaw + 0.095 m palm offset) by hand from the figures' joint origins: waist roll, shoulder
  // pitch (rpy ≈ (0.27931, 0, 0)), shoulder roll (rpy (−0.27925, 0, 0), cancelling it), then the
  // straight chain yaw → elbow → wrist roll → pitch → yaw → palm point (the q = 0 forearm points forward).
  // Neglecting the 5e-5 / 2e-4 rad pitch/yaw of the shoulder origin costs < 1e-4 m.
  const Vector3d chain = Vector3d(0, 0.00624, -0.1032) + Vector3d(0.015783, 0, -0.080518) +
                         Vector3d(0.1, 0.00188791, -0.01) + Vector3d(0.038, 0, 0) + Vector3d(0.046, 0, 0) +
                         Vector3d(0.095, 0, 0);
  const Vector3d hand = Vector3d(-0.0039635, 0, 0.044) + Vector3d(0.0039563, 0.10022, 0.24778) +
                        Eigen::AngleAxisd(0.27931, Vector3d::UnitX()) * Vector3d(0, 0.038, -0.013831) +
                        Eigen::AngleAxisd(0.27931 - 0.27925, Vector3d::UnitX()) * chain;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(z[static_cast<size_t>(L::kKeyBodies + a)], hand[a], 5e-4) << a;
  // The right hand mirrors it; the head is above the pelvis.
  EXPECT_NEAR(z[L::kKeyBodies + 3], z[L::kKeyBodies + 0], 1e-3);
  EXPECT_NEAR(z[L::kKeyBodies + 4], -z[L::kKeyBodies + 1], 1e-3);
  EXPECT_NEAR(z[L::kKeyBodies + 5], z[L::kKeyBodies + 2], 1e-3);
  EXPECT_GT(z[L::kKeyBodies + 14], 0.3);
  EXPECT_LT(std::abs(z[L::kKeyBodies + 12]), 0.05);
}

TEST(MotionAmpObs, YawAndHorizontalShiftLeaveZUnchanged) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MotionPose pose;
  for (int j = 0; j < motion::kNumJoints; ++j) {
    pose.q[static_cast<size_t>(j)] = 0.3 * u(rng);
    pose.qd[static_cast<size_t>(j)] = u(rng);
  }
  motion::AmpFrame f = pose.frame();
  f.p_WR = Vector3d(0.1, 0.2, 0.6);
  f.q_WR = Quaterniond(Eigen::AngleAxisd(0.4, Vector3d(1, 0.5, 0).normalized()));
  f.v_WR = Vector3d(0.3, -0.2, 0.1);
  f.w_WR = Vector3d(-0.5, 0.7, 0.2);
  const auto z0 = motion_z(obs, f);
  // Rotating the whole state about world z and shifting it horizontally is invisible to z.
  const Eigen::AngleAxisd yaw(1.9, Vector3d::UnitZ());
  motion::AmpFrame g = f;
  g.p_WR = yaw * f.p_WR + Vector3d(3.0, -2.0, 0.0);
  g.q_WR = Quaterniond(yaw) * f.q_WR;
  g.v_WR = yaw * f.v_WR;
  g.w_WR = yaw * f.w_WR;
  const auto z1 = motion_z(obs, g);
  for (int d = 0; d < motion::kAmpObsDim; ++d) EXPECT_NEAR(z0[static_cast<size_t>(d)], z1[static_cast<size_t>(d)], 1e-9) << d;
  // Raising the terrain by 0.1 lowers the height slice by 0.1 and nothing else.
  g.terrain_height = 0.1;
  const auto z2 = motion_z(obs, g);
  EXPECT_NEAR(z2[L::kHeight], z0[L::kHeight] - 0.1, 1e-12);
}

TEST(MotionAmpObs, HeadingFrameVelocitiesByHand) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  MotionPose pose;
  motion::AmpFrame f = pose.frame();
  const double psi = 0.7;
  f.q_WR = Quaterniond(Eigen::AngleAxisd(psi, Vector3d::UnitZ()));
  f.v_WR = Vector3d(1.0, 0.0, 0.0);
  f.w_WR = Vector3d(0.0, 0.0, 0.5);
  const auto z = motion_z(obs, f);
  EXPECT_NEAR(z[L::kLinVelH + 0], std::cos(psi), 1e-12);
  EXPECT_NEAR(z[L::kLinVelH + 1], -std::sin(psi), 1e-12);
  EXPECT_NEAR(z[L::kLinVelH + 2], 0.0, 1e-12);
  EXPECT_NEAR(z[L::kAngVelH + 2], 0.5, 1e-12);
  // Gravity in the base frame is still straight down for a pure yaw.
  EXPECT_NEAR(z[L::kGravityB + 2], -1.0, 1e-12);
}

TEST(MotionAmpObs, SlopeHeightAlongTheNormalAndTangentVelocity) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  MotionPose pose;
  motion::AmpFrame f = pose.frame();
  const double beta = 15.0 * M_PI / 180.0;  // uphill along +x
  f.n_W = Vector3d(-std::sin(beta), 0.0, std::cos(beta));
  f.terrain_height = 0.2;
  f.p_WR = Vector3d(0.0, 0.0, 1.0);
  f.v_WR = 0.4 * Vector3d(std::cos(beta), 0.0, std::sin(beta));  // walking up the slope
  const auto z = motion_z(obs, f);
  // Distance to the tangent plane through (0, 0, 0.2): 0.8 cos β.
  EXPECT_NEAR(z[L::kHeight], 0.8 * std::cos(beta), 1e-12);
  EXPECT_NEAR(z[L::kLinVelH + 0], 0.4, 1e-12);
  EXPECT_NEAR(z[L::kLinVelH + 2], 0.0, 1e-12);
  // The heading frame tilts with the slope: a body point's height along n_W, not along world z.
  const Eigen::Matrix3d R_WH = motion::heading_frame(Eigen::Matrix3d::Identity(), f.n_W);
  EXPECT_NEAR((R_WH.transpose() * R_WH - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R_WH.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(R_WH.col(0).dot(Vector3d(std::cos(beta), 0, std::sin(beta))), 1.0, 1e-12);
}

TEST(MotionAmpObs, HeadingFrameFallbacksAndDegenerateNormal) {
  // Lying with the base x axis along the normal (face-down pitch −90° about y): fallback to world x.
  const Eigen::Matrix3d R_up = Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitY()).toRotationMatrix();
  ASSERT_NEAR(R_up.col(0).z(), 1.0, 1e-12);
  Eigen::Matrix3d H = motion::heading_frame(R_up, Vector3d::UnitZ());
  EXPECT_NEAR((H.col(0) - Vector3d::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((H.col(1) - Vector3d::UnitY()).norm(), 0.0, 1e-12);
  // Normal along world x and base x along it: fallback to world y.
  const Eigen::Matrix3d R_x = Eigen::Matrix3d::Identity();
  H = motion::heading_frame(R_x, Vector3d::UnitX());
  EXPECT_NEAR((H.col(0) - Vector3d::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((H.col(2) - Vector3d::UnitX()).norm(), 0.0, 1e-12);
  // Zero and NaN normals are replaced by world z; an unnormalized normal is normalized.
  for (const Vector3d& n : {Vector3d(0, 0, 0), Vector3d(NAN, 0, 1), Vector3d(0, 0, 7)}) {
    H = motion::heading_frame(Eigen::Matrix3d::Identity(), n);
    EXPECT_NEAR((H - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(MotionAmpObs, FloatAndDoubleOutputsAgree) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  MotionPose pose;
  pose.q[3] = 1.0;
  pose.q[18] = 0.5;
  motion::AmpFrame f = pose.frame();
  f.q_WR = Quaterniond(Eigen::AngleAxisd(1.2, Vector3d(0, 1, 0)));
  f.p_WR = Vector3d(0, 0, 0.2);
  const auto zd = motion_z(obs, f);
  std::array<float, motion::kAmpObsDim> zf{};
  auto ws = kin->make_result();
  obs.compute(f, ws, zf.data());
  for (int d = 0; d < motion::kAmpObsDim; ++d) EXPECT_NEAR(zf[static_cast<size_t>(d)], zd[static_cast<size_t>(d)], 1e-6);
  // A prone-ish pitch points gravity along the base x axis: g_B ≈ (−sin θ… ) = R_WBᵀ(0,0,−1).
  EXPECT_NEAR(zd[L::kGravityB + 0], std::sin(1.2), 1e-12);
  EXPECT_NEAR(zd[L::kGravityB + 2], -std::cos(1.2), 1e-12);
}

TEST(MotionAmpObs, StepSignalsGiveTheSameZAsTheRawState) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<float, motion::kNumJoints> qf{}, qdf{};
  MotionPose pose;
  for (int j = 0; j < motion::kNumJoints; ++j) {
    qf[static_cast<size_t>(j)] = static_cast<float>(0.3 * u(rng));
    qdf[static_cast<size_t>(j)] = static_cast<float>(u(rng));
    pose.q[static_cast<size_t>(j)] = qf[static_cast<size_t>(j)];
    pose.qd[static_cast<size_t>(j)] = qdf[static_cast<size_t>(j)];
  }
  motion::AmpFrame raw = pose.frame();
  raw.p_WR = Vector3d(1.0, 2.0, 0.55);
  raw.q_WR = Quaterniond(Eigen::AngleAxisd(0.8, Vector3d(0.2, 1, 0.3).normalized()));
  raw.v_WR = Vector3d(0.2, 0.1, -0.3);
  raw.w_WR = Vector3d(0.4, -0.2, 0.9);
  raw.n_W = Vector3d(0.1, -0.2, 1.0).normalized();
  raw.terrain_height = 0.05;
  unirelo::StepSignals<float> s;
  s.R_WB = raw.q_WR.toRotationMatrix().cast<float>();
  s.v_WR = raw.v_WR.cast<float>();
  s.w_WR = raw.w_WR.cast<float>();
  s.n_W = raw.n_W.cast<float>();
  s.h = static_cast<float>(raw.n_W.z() * (0.55 - 0.05));
  s.num_joints = motion::kNumJoints;
  s.q = qf.data();
  s.qd = qdf.data();
  std::array<double, motion::kNumJoints> qb{}, qdb{};
  const motion::AmpFrame f = motion::amp_frame_from_signals(s, qb, qdb);
  const auto z0 = motion_z(obs, raw), z1 = motion_z(obs, f);
  for (int d = 0; d < motion::kAmpObsDim; ++d) EXPECT_NEAR(z0[static_cast<size_t>(d)], z1[static_cast<size_t>(d)], 2e-6) << d;
  s.num_joints = 12;
  EXPECT_THROW((void)motion::amp_frame_from_signals(s, qb, qdb), std::invalid_argument);
}

TEST(MotionAmpObs, MissingKeyBodyThrows) {
  MOTION_REQUIRE_MODEL(kin);
  auto keys = motion::default_key_bodies(*kin);
  keys[4].link = "no_such_link";
  EXPECT_THROW(motion::AmpObservation(*kin, keys), std::runtime_error);
}

}  // namespace
