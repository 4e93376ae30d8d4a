// The shipped get-up clips pass the clip check (docs/motions.md, "Clip check"): no penetration,
// the CoM over the support in quasi-static frames, the load-bearing bodies on the floor at the key
// poses, joints inside the URDF limits, the chest turned to the floor. $UNIRELO_MOTION_DIR points
// the test at another directory of clips (with its keyposes.txt), e.g. an older set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "motion/clip_check.hpp"
#include "motion_test_util.hpp"

namespace {

std::string motion_dir() {
  if (const char* env = std::getenv("UNIRELO_MOTION_DIR")) return env;
  return UNIRELO_MOTION_DATA_DIR_DEFAULT;
}

// Thresholds (docs/motions.md).
constexpr double kMaxPenetration = 0.005;     // [m]
constexpr double kMaxSlowOutsideFrac = 0.10;  // slow frames with the CoM > 2 cm outside the support hull
constexpr double kMaxKeyBodyHeight = 0.02;    // load-bearing bodies at their key poses [m]

TEST(MotionGetupPlausibility, ShippedGetupsPassTheCheck) {
  MOTION_REQUIRE_MODEL(kin);
  const std::vector<motion::KeyPoseProbe> probes = motion::load_key_poses(motion_dir() + "/keyposes.txt");
  auto fk = kin->make_result();
  for (const char* name : {"getup_prone", "getup_supine", "getup_side"}) {
    const motion::MotionClip c = motion::load_lafan_g1_csv(motion_dir() + "/" + name + ".csv", 30.0);
    const motion::ClipCheck r = motion::check_clip(*kin, c);
    EXPECT_LE(r.max_penetration, kMaxPenetration) << name;
    EXPECT_LE(r.max_float, kMaxPenetration) << name;
    EXPECT_EQ(r.max_joint_excess, 0.0) << name;
    EXPECT_GT(r.slow_frames, c.num_frames() / 3) << name;
    EXPECT_LE(r.frac_outside_slow_tol, kMaxSlowOutsideFrac) << name;
    EXPECT_GT(r.max_chest_down, 0.9) << name;  // lies (or rolls) face down at some point
    EXPECT_LE(c.duration(), 6.0) << name;  // 4-6 s get-ups
    // No splits or twisted legs (the contact rows alone would accept them), and the policy's
    // action |a| = |q − q_default| / 0.25 at hip pitch and knee stays below 10.
    for (int k = 0; k < c.num_frames(); ++k)
      for (int b : {0, 6}) {
        ASSERT_LE(std::abs(c.q(b + 1, k)), 0.6) << name << " frame " << k << " hip roll";
        ASSERT_LE(std::abs(c.q(b + 2, k)), 0.6) << name << " frame " << k << " hip yaw";
        ASSERT_LE(std::abs(c.q(b + 0, k) + 0.1) / 0.25, 10.0) << name << " frame " << k << " hip pitch";
        ASSERT_LE(std::abs(c.q(b + 3, k) - 0.3) / 0.25, 10.0) << name << " frame " << k << " knee";
      }
    int probed = 0;
    for (const motion::KeyPoseProbe& p : probes) {
      if (p.clip != std::string(name) + ".csv") continue;
      ASSERT_LT(p.frame, c.num_frames()) << name << " " << p.pose;
      ++probed;
      const Eigen::VectorXd q = c.q.col(p.frame);
      kin->forward(c.p_WR.col(p.frame), c.orientation(p.frame), q.data(), fk);
      for (const std::string& b : p.bodies)
        EXPECT_LE(motion::body_height(*kin, fk, motion::body_group_links(*kin, b)), kMaxKeyBodyHeight)
            << name << " " << p.pose << " frame " << p.frame << " " << b;
    }
    EXPECT_GE(probed, 2) << name;
  }
}

}  // namespace
