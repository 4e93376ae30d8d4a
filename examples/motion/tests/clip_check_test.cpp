// The clip check (motion/clip_check.hpp): hull and signed distance against hand-computed cases and
// brute force, collision points against Kinematics::lowest_height, and check_clip on synthetic clips
// of the G1 (standing, sunk, lifted, sliding).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "motion/clip_check.hpp"
#include "motion_test_util.hpp"

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(MotionClipCheck, HullOfASquareWithInteriorAndCollinearPoints) {
  // Unit square corners, its centre, an edge midpoint and a duplicate: the hull is the 4 corners, CCW.
  const std::vector<Vector2d> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {1, 1}};
  std::vector<Vector2d> hull;
  motion::convex_hull_2d(pts, hull);
  ASSERT_EQ(hull.size(), 4u);
  double area2 = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vector2d &a = hull[i], &b = hull[(i + 1) % hull.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area2, 2.0, 1e-12);  // +: counter-clockwise, area 1
}

TEST(MotionClipCheck, SignedDistanceHandComputed) {
  std::vector<Vector2d> hull;
  motion::convex_hull_2d({{0, 0}, {2, 0}, {2, 1}, {0, 1}}, hull);  // 2 × 1 rectangle
  EXPECT_NEAR(motion::signed_hull_distance(hull, {1.0, 0.5}), -0.5, 1e-12);  // centre: 0.5 to the long edges
  EXPECT_NEAR(motion::signed_hull_distance(hull, {0.2, 0.5}), -0.2, 1e-12);  // nearer the left edge
  EXPECT_NEAR(motion::signed_hull_distance(hull, {3.0, 0.5}), 1.0, 1e-12);   // 1 m right of it
  EXPECT_NEAR(motion::signed_hull_distance(hull, {3.0, 2.0}), std::sqrt(2.0), 1e-12);  // off a corner
  EXPECT_NEAR(motion::signed_hull_distance(hull, {2.0, 0.5}), 0.0, 1e-12);   // on the boundary
  // A right triangle (0,0), (3,0), (0,3): its centroid (1,1) is 1 from both legs and
  // |1 + 1 − 3| / √2 = 0.707 from the hypotenuse, the nearest edge.
  motion::convex_hull_2d({{0, 0}, {3, 0}, {0, 3}}, hull);
  EXPECT_NEAR(motion::signed_hull_distance(hull, {1, 1}), -1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(motion::signed_hull_distance(hull, {0.5, 1.0}), -0.5, 1e-12);  // leg x = 0 (hypotenuse: 1.06)
}

TEST(MotionClipCheck, DegenerateInput) {
  std::vector<Vector2d> hull;
  motion::convex_hull_2d({}, hull);
  EXPECT_TRUE(hull.empty());
  EXPECT_TRUE(std::isinf(motion::signed_hull_distance(hull, {0, 0})));
  motion::convex_hull_2d({{1, 1}, {1, 1}}, hull);
  ASSERT_EQ(hull.size(), 1u);
  EXPECT_NEAR(motion::signed_hull_distance(hull, {4, 5}), 5.0, 1e-12);
  motion::convex_hull_2d({{0, 0}, {1, 0}, {2, 0}, {std::nan(""), 0}}, hull);  // collinear, NaN dropped
  ASSERT_EQ(hull.size(), 2u);
  EXPECT_NEAR(motion::signed_hull_distance(hull, {1, 0}), 0.0, 1e-12);  // on the segment: no interior
  EXPECT_NEAR(motion::signed_hull_distance(hull, {1, 2}), 2.0, 1e-12);
  EXPECT_NEAR(motion::signed_hull_distance(hull, {-3, 4}), 5.0, 1e-12);
  EXPECT_TRUE(std::isnan(motion::signed_hull_distance(hull, {std::nan(""), 0})));
}

TEST(MotionClipCheck, SignedDistanceMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vector2d> pts(3 + trial % 12);
    for (Vector2d& p : pts) p = Vector2d(u(rng), u(rng));
    std::vector<Vector2d> hull;
    motion::convex_hull_2d(pts, hull);
    const Vector2d q(1.5 * u(rng), 1.5 * u(rng));
    // Brute force: inside iff left of (or on) every CCW edge; distance = min over edges.
    bool inside = hull.size() >= 3;
    double d = 1e9;
    for (size_t i = 0; i < hull.size(); ++i) {
      const Vector2d a = hull[i], b = hull[(i + 1) % hull.size()];
      const Vector2d e = b - a, w = q - a;
      if (e.x() * w.y() - e.y() * w.x() < 0) inside = false;
      const double t = std::clamp(w.dot(e) / e.squaredNorm(), 0.0, 1.0);
      d = std::min(d, (a + t * e - q).norm());
    }
    // Every input point is inside or on the hull.
    for (const Vector2d& p : pts) ASSERT_LE(motion::signed_hull_distance(hull, p), 1e-12);
    ASSERT_NEAR(motion::signed_hull_distance(hull, q), inside ? -d : d, 1e-12) << trial;
  }
}

TEST(MotionClipCheck, CollisionPointsReachTheLowestPoint) {
  MOTION_REQUIRE_MODEL(kin);
  auto fk = kin->make_result();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector3d> pts;
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, motion::kNumJoints> q{};
    for (int j = 0; j < motion::kNumJoints; ++j)
      q[static_cast<size_t>(j)] = kin->q_lower()[static_cast<size_t>(j)] +
                                  0.5 * (u(rng) + 1) * (kin->q_upper()[static_cast<size_t>(j)] - kin->q_lower()[static_cast<size_t>(j)]);
    const Eigen::Quaterniond R(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
    kin->forward(Vector3d(0, 0, 0.5), R, q.data(), fk);
    motion::collision_points_W(*kin, fk, pts);
    double low = 1e9;
    for (const Vector3d& p : pts) low = std::min(low, p.z());
    // Every primitive's lowest point is among the collision points (boxes: a corner; spheres and
    // capsules: the support point), so their minimum is the model's lowest point.
    ASSERT_NEAR(low, kin->lowest_height(fk, Vector3d::UnitZ()), 1e-9) << trial;
  }
}

// A standing G1 clip (default pose, feet flat, lowest point at z = 0), T frames.
motion::MotionClip standing_clip(const motion::Kinematics& kin, int T) {
  motion::MotionClip c;
  c.name = "stand";
  c.fps = 30;
  c.resize(T);
  std::array<double, motion::kNumJoints> q{};
  for (int s = 0; s < 2; ++s) {
    q[static_cast<size_t>(6 * s + 0)] = -0.1;
    q[static_cast<size_t>(6 * s + 3)] = 0.3;
    q[static_cast<size_t>(6 * s + 4)] = -0.2;
  }
  auto fk = kin.make_result();
  kin.forward(Vector3d(0, 0, 1.0), Eigen::Quaterniond::Identity(), q.data(), fk);
  const double z = 1.0 - kin.lowest_height(fk, Vector3d::UnitZ());
  for (int k = 0; k < T; ++k) {
    c.p_WR.col(k) = Vector3d(0, 0, z);
    c.quat_WR.col(k) = Eigen::Vector4d(0, 0, 0, 1);
    for (int j = 0; j < motion::kNumJoints; ++j) c.q(j, k) = q[static_cast<size_t>(j)];
  }
  return c;
}

TEST(MotionClipCheck, StandingClipIsInsideItsFeet) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::ClipCheck r = motion::check_clip(*kin, standing_clip(*kin, 10));
  ASSERT_EQ(r.frames.size(), 10u);
  EXPECT_EQ(r.slow_frames, 10);
  EXPECT_EQ(r.frac_outside, 0.0);
  EXPECT_LT(r.worst_distance, -0.02);  // the CoM is a few cm inside the two-foot polygon
  EXPECT_NEAR(r.max_penetration, 0.0, 1e-9);
  EXPECT_NEAR(r.max_float, 0.0, 1e-9);
  EXPECT_EQ(r.max_joint_excess, 0.0);
  EXPECT_NEAR(r.max_chest_down, 0.0, 0.1);  // upright: the chest faces the horizon
  // Support: the sole spheres and the bottom corners of the sole boxes (within 2 cm), nothing else.
  EXPECT_EQ(r.frames[0].support_size, 8 + 8);
}

TEST(MotionClipCheck, SunkLiftedAndSlidingClips) {
  MOTION_REQUIRE_MODEL(kin);
  motion::MotionClip c = standing_clip(*kin, 31);
  // Frames 0-9 sunk by 1 cm, 10-19 lifted by 5 cm (no support: CoM "infinitely" outside), 20-30
  // sliding at 0.6 m/s (not slow).
  for (int k = 0; k < 10; ++k) c.p_WR(2, k) -= 0.01;
  for (int k = 10; k < 20; ++k) c.p_WR(2, k) += 0.05;
  for (int k = 20; k < 31; ++k) c.p_WR(0, k) += 0.02 * (k - 20);
  c.q(3, 15) = kin->q_upper()[3] + 0.1;  // one knee over its limit (in a lifted frame)
  const motion::ClipCheck r = motion::check_clip(*kin, c);
  EXPECT_NEAR(r.max_penetration, 0.01, 1e-9);
  EXPECT_NEAR(r.max_float, 0.05, 1e-9);
  EXPECT_NEAR(r.max_joint_excess, 0.1, 1e-9);
  for (int k = 10; k < 20; ++k) {
    EXPECT_EQ(r.frames[static_cast<size_t>(k)].support_size, 0) << k;
    EXPECT_TRUE(std::isinf(r.frames[static_cast<size_t>(k)].com_distance)) << k;
  }
  EXPECT_NEAR(r.frac_outside, 10.0 / 31.0, 1e-12);
  for (int k = 21; k < 30; ++k) {
    EXPECT_NEAR(r.frames[static_cast<size_t>(k)].com_speed, 0.6, 1e-6) << k;
    EXPECT_FALSE(r.frames[static_cast<size_t>(k)].slow) << k;
  }
  EXPECT_THROW((void)motion::check_clip(*kin, motion::MotionClip{}), std::invalid_argument);
}

TEST(MotionClipCheck, KeyPoseFileAndBodies) {
  MOTION_REQUIRE_MODEL(kin);
  motion_test::TempDir dir;
  const auto ok = motion::load_key_poses(dir.write("k.txt", "# c\n\na.csv 12 push_up left_hand right_knee  # x\n"));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].clip, "a.csv");
  EXPECT_EQ(ok[0].frame, 12);
  EXPECT_EQ(ok[0].pose, "push_up");
  EXPECT_EQ(ok[0].bodies, (std::vector<std::string>{"left_hand", "right_knee"}));
  EXPECT_THROW((void)motion::load_key_poses(dir.write("b.txt", "a.csv x push_up left_hand\n")), std::runtime_error);
  EXPECT_THROW((void)motion::load_key_poses(dir.write("c.txt", "a.csv 3 push_up\n")), std::runtime_error);
  EXPECT_THROW((void)motion::body_group_links(*kin, "tail"), std::runtime_error);
  // The feet of the standing clip touch (0), its hands hang well above the floor.
  const motion::MotionClip c = standing_clip(*kin, 1);
  auto fk = kin->make_result();
  Eigen::VectorXd q = c.q.col(0);
  kin->forward(c.p_WR.col(0), c.orientation(0), q.data(), fk);
  EXPECT_NEAR(motion::body_height(*kin, fk, motion::body_group_links(*kin, "left_foot")), 0.0, 1e-9);
  EXPECT_GT(motion::body_height(*kin, fk, motion::body_group_links(*kin, "right_hand")), 0.4);
}

}  // namespace
