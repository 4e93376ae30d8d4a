// Kinematics: FK against hand computation, mass/CoM against the G1 figures, lowest point against
// brute force over primitive vertices/rim samples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "motion/kinematics.hpp"
#include "motion_test_util.hpp"

namespace {

using Eigen::Vector3d;

Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }

// Joint origins of the left leg, copied from the G1 figures table (g1_29dof_figures.json, joints).
const Vector3d kHipPitch(0.0, 0.064452, -0.1027);
const Vector3d kHipRoll(0.0, 0.052, -0.030465);   // rpy (0, -0.1749, 0)
const Vector3d kHipYaw(0.025001, 0.0, -0.12412);
const Vector3d kKnee(-0.078273, 0.0021489, -0.17734);  // rpy (0, 0.1749, 0)
const Vector3d kAnklePitch(0.0, -9.4445e-05, -0.30001);
const Vector3d kAnkleRoll(0.0, 0.0, -0.017558);

std::array<double, motion::kNumJoints> zeros() { return {}; }

// The motion part reads the one shared joint-name table (g1_common/joint_names.hpp), not a copy.
TEST(MotionKinematics, JointNamesAreTheSharedTable) {
  EXPECT_EQ(&motion::kJointNames, &g1_common::kJointNames);
  static_assert(motion::kNumJoints == 29, "G1 29-DoF");
  EXPECT_STREQ(motion::kJointNames[3], "left_knee_joint");
  EXPECT_STREQ(motion::kJointNames[9], "right_knee_joint");
}

TEST(MotionKinematics, MassAndComMatchFigures) {
  MOTION_REQUIRE_MODEL(kin);
  // g1_29dof_figures.json: total_mass_kg = 33.341142.
  EXPECT_NEAR(kin->total_mass(), 33.341142, 1e-3);
  // checks_q0.whole_body_com_world = (0.02033, 8.226e-05, 0.7043) for the pelvis at (0, 0, 0.793), q = 0.
  auto fk = kin->make_result();
  const auto q = zeros();
  kin->forward(Vector3d(0, 0, 0.793), Eigen::Quaterniond::Identity(), q.data(), fk);
  const Vector3d c = kin->com_W(fk);
  EXPECT_NEAR(c.x(), 0.02033, 5e-4);
  EXPECT_NEAR(c.y(), 8.226e-05, 5e-4);
  EXPECT_NEAR(c.z(), 0.7043, 5e-4);
}

TEST(MotionKinematics, SolePointsAtZeroPoseMatchFigures) {
  MOTION_REQUIRE_MODEL(kin);
  auto fk = kin->make_result();
  const auto q = zeros();
  kin->forward(Vector3d(0, 0, 0.793), Eigen::Quaterniond::Identity(), q.data(), fk);
  std::array<Vector3d, 8> p;
  kin->sole_points_W(fk, p);
  // checks_q0.left/right_foot_sphere_centres_world.
  const double expected[8][3] = {{-0.05, 0.1435, 0.006136},  {-0.05, 0.09351, 0.006136},
                                 {0.12, 0.1485, 0.006136},   {0.12, 0.08851, 0.006136},
                                 {-0.05, -0.09351, 0.006136}, {-0.05, -0.1435, 0.006136},
                                 {0.12, -0.08851, 0.006136}, {0.12, -0.1485, 0.006136}};
  for (int i = 0; i < 8; ++i)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(p[static_cast<size_t>(i)][a], expected[i][a], 2e-4) << i << " " << a;
  // checks_q0.foot_sphere_bottom_z_world = 0.001136: the lowest body point (foot spheres, r = 5 mm).
  Vector3d low;
  const double h = kin->lowest_height(fk, Vector3d::UnitZ(), &low);
  EXPECT_NEAR(h, 0.001136, 2e-4);
  EXPECT_NEAR(low.z(), h, 1e-12);
  // Restricted to the torso (no foot): higher than the feet; to nothing: +inf.
  std::vector<char> mask(static_cast<size_t>(kin->num_links()), 0);
  mask[static_cast<size_t>(kin->require_link("torso_link"))] = 1;
  EXPECT_GT(kin->lowest_height(fk, Vector3d::UnitZ(), nullptr, &mask), 0.5);
  std::fill(mask.begin(), mask.end(), 0);
  EXPECT_TRUE(std::isinf(kin->lowest_height(fk, Vector3d::UnitZ(), nullptr, &mask)));
  mask[static_cast<size_t>(kin->left_foot())] = 1;
  EXPECT_NEAR(kin->lowest_height(fk, Vector3d::UnitZ(), nullptr, &mask), 0.001136, 2e-4);
}

TEST(MotionKinematics, HipPitchAndRollMoveTheKneeAsComputedByHand) {
  MOTION_REQUIRE_MODEL(kin);
  const int knee = kin->require_link("left_knee_link");
  const int ankle = kin->require_link("left_ankle_roll_link");
  auto fk = kin->make_result();
  for (double theta : {-0.7, 0.0, 0.3, 1.2}) {
    for (double phi : {0.0, 0.25}) {
      auto q = zeros();
      q[0] = theta;  // left_hip_pitch (axis y)
      q[1] = phi;    // left_hip_roll (axis x)
      kin->forward(Vector3d::Zero(), Eigen::Quaterniond::Identity(), q.data(), fk);
      // Knee frame origin: hip pitch joint, rotate by θ about y, roll origin, then the −0.1749 rad
      // pitched roll frame rotated by φ about x, holding the yaw origin and the knee origin.
      const Eigen::Matrix3d R_roll = Ry(theta) * Ry(-0.1749) * Rx(phi);
      const Vector3d p_knee = kHipPitch + Ry(theta) * kHipRoll + R_roll * (kHipYaw + kKnee);
      EXPECT_LT((fk.X_WL[static_cast<size_t>(knee)].translation() - p_knee).norm(), 1e-5) << theta << " " << phi;
      // Ankle roll origin: knee frame is pitched back by +0.1749, cancelling the roll-frame pitch.
      const Vector3d p_ankle = p_knee + R_roll * Ry(0.1749) * (kAnklePitch + kAnkleRoll);
      EXPECT_LT((fk.X_WL[static_cast<size_t>(ankle)].translation() - p_ankle).norm(), 1e-5);
    }
  }
}

TEST(MotionKinematics, RootPoseActsRigidlyOnAllLinks) {
  MOTION_REQUIRE_MODEL(kin);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<double, motion::kNumJoints> q{};
  for (double& v : q) v = 0.3 * u(rng);
  auto a = kin->make_result(), b = kin->make_result();
  kin->forward(Vector3d::Zero(), Eigen::Quaterniond::Identity(), q.data(), a);
  const Eigen::Quaterniond r = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  const Vector3d t(u(rng), u(rng), u(rng));
  kin->forward(t, r, q.data(), b);
  for (int i = 0; i < kin->num_links(); ++i) {
    const Vector3d expect = r * a.X_WL[static_cast<size_t>(i)].translation() + t;
    EXPECT_LT((b.X_WL[static_cast<size_t>(i)].translation() - expect).norm(), 1e-9);
  }
  // A partial FK over the ancestors of a link gives that link's exact pose.
  const int hand = kin->require_link("left_wrist_yaw_link");
  const std::vector<char> mask = kin->ancestor_mask({hand});
  EXPECT_EQ(mask[0], 1);
  EXPECT_EQ(mask[static_cast<size_t>(kin->left_foot())], 0);
  auto c = kin->make_result();
  kin->forward(t, r, q.data(), c, &mask);
  EXPECT_LT((c.X_WL[static_cast<size_t>(hand)].matrix() - b.X_WL[static_cast<size_t>(hand)].matrix()).norm(), 1e-12);
  // The CoM moves the same way.
  EXPECT_LT((kin->com_W(b) - (r * kin->com_W(a) + t)).norm(), 1e-9);
}

TEST(MotionKinematics, LimitsAreInMotorOrder) {
  MOTION_REQUIRE_MODEL(kin);
  // Figures table: knee [-0.087267, 2.8798]; left hip roll [-0.5236, 2.9671], right [-2.9671, 0.5236].
  EXPECT_NEAR(kin->q_lower()[3], -0.087267, 1e-6);
  EXPECT_NEAR(kin->q_upper()[9], 2.8798, 1e-6);
  EXPECT_NEAR(kin->q_lower()[1], -0.5236, 1e-6);
  EXPECT_NEAR(kin->q_lower()[7], -2.9671, 1e-6);
  EXPECT_NEAR(kin->q_upper()[7], 0.5236, 1e-6);
}

// A synthetic 29-joint star model whose root carries a rotated box and a rotated cylinder.
std::string synthetic_urdf(bool with_box) {
  std::ostringstream os;
  os << "<robot name='t'><link name='pelvis'><inertial><mass value='1'/><origin xyz='0 0 0'/>"
        "<inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial>";
  if (with_box)
    os << "<collision><origin xyz='0.1 -0.2 0.3' rpy='0.4 0.5 0.6'/><geometry><box size='0.2 0.3 0.5'/></geometry></collision>"
          "<collision><origin xyz='-0.3 0.1 0.0' rpy='1.0 -0.3 0.2'/><geometry><cylinder radius='0.07' length='0.4'/></geometry></collision>";
  os << "</link>";
  for (int i = 0; i < motion::kNumJoints; ++i) {
    const std::string child = i == 5 ? "left_ankle_roll_link" : i == 11 ? "right_ankle_roll_link" : "l" + std::to_string(i);
    os << "<link name='" << child << "'/><joint name='" << motion::kJointNames[static_cast<size_t>(i)]
       << "' type='revolute'><parent link='pelvis'/><child link='" << child
       << "'/><origin xyz='0 0 3'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
  }
  os << "</robot>";
  return os.str();
}

TEST(MotionKinematics, LowestPointOfPrimitivesMatchesBruteForce) {
  for (bool capsules : {false, true}) {
  const motion::Kinematics kin = motion::Kinematics::from_urdf_string(synthetic_urdf(true), "synthetic", {capsules});
  ASSERT_EQ(kin.colliders().size(), 2u);
  auto fk = kin.make_result();
  std::array<double, motion::kNumJoints> q{};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond r = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    kin.forward(Vector3d(0, 0, 1), r, q.data(), fk);
    const Vector3d n = Vector3d(0.3 * u(rng), 0.3 * u(rng), 1.0).normalized();
    // Brute force: box vertices, dense cylinder rim samples and the sole points.
    double brute = 1e9;
    std::array<Vector3d, 8> soles;
    kin.sole_points_W(fk, soles);
    for (const Vector3d& p : soles) brute = std::min(brute, n.dot(p));
    for (const motion::Collider& c : kin.colliders()) {
      const Eigen::Isometry3d X = fk.X_WL[0] * c.X_LG;
      if (c.type == motion::Collider::Type::kBox) {
        for (int m = 0; m < 8; ++m) {
          const Vector3d v((m & 1 ? 1 : -1) * c.size.x(), (m & 2 ? 1 : -1) * c.size.y(), (m & 4 ? 1 : -1) * c.size.z());
          brute = std::min(brute, n.dot(X * v));
        }
      } else if (c.type == motion::Collider::Type::kCapsule) {
        // Capsule: dense samples of the two end spheres.
        for (int k = 0; k < 200; ++k)
          for (int l = 0; l <= 100; ++l) {
            const double az = 2 * M_PI * k / 200.0, el = M_PI * l / 100.0;
            const Vector3d s(std::sin(el) * std::cos(az), std::sin(el) * std::sin(az), std::cos(el));
            for (double e : {-1.0, 1.0}) brute = std::min(brute, n.dot(X * (c.size.x() * s + Vector3d(0, 0, e * c.size.y()))));
          }
      } else {
        for (int k = 0; k < 20000; ++k) {
          const double a = 2 * M_PI * k / 20000.0;
          for (double s : {-1.0, 1.0})
            brute = std::min(brute, n.dot(X * Vector3d(c.size.x() * std::cos(a), c.size.x() * std::sin(a), s * c.size.y())));
        }
      }
    }
    EXPECT_NEAR(kin.lowest_height(fk, n), brute, capsules ? 5e-5 : 1e-6) << trial;
    EXPECT_LE(kin.lowest_height(fk, n), brute + 1e-12);
  }
  }
}

TEST(MotionKinematics, RejectsModelsWithoutTheG1Joints) {
  std::string xml = synthetic_urdf(false);
  const std::string name = "waist_yaw_joint";
  xml.replace(xml.find(name), name.size(), "waist_yow_joint");
  try {
    (void)motion::Kinematics::from_urdf_string(xml, "bad.urdf");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("waist_yow_joint"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)motion::Kinematics::from_urdf_string("<robot", "junk"), std::runtime_error);
  EXPECT_THROW((void)motion::Kinematics::from_urdf_file("/nonexistent/x.urdf"), std::runtime_error);
}

}  // namespace
