// The shipped default clips (examples/data/motions, written by author_clips): joint limits, ground
// contact in every frame, the manifest's branches, and the walk's speed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "motion/reference_set.hpp"
#include "motion_test_util.hpp"

namespace {

using Eigen::Vector3d;
using L = motion::AmpObsLayout;

std::string motion_manifest_path() { return std::string(UNIRELO_MOTION_DATA_DIR_DEFAULT) + "/manifest.txt"; }

TEST(MotionAuthoredClips, EveryFrameWithinLimitsAndTouchingTheGround) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::Manifest man = motion::load_manifest(motion_manifest_path());
  auto fk = kin->make_result();
  int files = 0;
  std::set<std::string> done;
  for (const motion::ManifestClip& c : man.clips) {
    if (!done.insert(c.file).second) continue;
    ++files;
    const motion::MotionClip clip = motion::load_lafan_g1_csv(man.dir + "/" + c.file, c.fps);
    ASSERT_GE(clip.duration(), 3.0) << c.file;
    for (int k = 0; k < clip.num_frames(); ++k) {
      Eigen::VectorXd q = clip.q.col(k);
      for (int j = 0; j < motion::kNumJoints; ++j) {
        ASSERT_GE(q[j], kin->q_lower()[static_cast<size_t>(j)]) << c.file << " frame " << k << " joint " << j;
        ASSERT_LE(q[j], kin->q_upper()[static_cast<size_t>(j)]) << c.file << " frame " << k << " joint " << j;
      }
      kin->forward(clip.p_WR.col(k), clip.orientation(k), q.data(), fk);
      // The lowest point of the body (collision primitives and sole points) is on the ground.
      ASSERT_LT(std::abs(kin->lowest_height(fk, Vector3d::UnitZ())), 5e-3) << c.file << " frame " << k;
    }
  }
  EXPECT_GE(files, 4);
}

TEST(MotionAuthoredClips, GetupsEndStandingAndWalksMoveForward) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::Manifest man = motion::load_manifest(motion_manifest_path());
  const motion::AmpObservation obs(*kin);
  for (const char* name : {"getup_prone", "getup_supine", "getup_side"}) {
    const motion::MotionClip c = motion::load_reference_clip(man.dir + "/" + name + ".csv", 30.0);
    const Eigen::MatrixXf z = motion::clip_observations(c, obs);
    // Starts lying (root below 0.3 m, gravity not along −z_B), ends upright near the standing height.
    EXPECT_LT(z(L::kHeight, 0), 0.3f) << name;
    EXPECT_GT(z(L::kGravityB + 2, 0), -0.5f) << name;
    const Eigen::Index e = z.cols() - 1;
    EXPECT_GT(z(L::kHeight, e), 0.7f) << name;
    EXPECT_LT(z(L::kGravityB + 2, e), -0.99f) << name;
    EXPECT_LT(z.block(L::kLinVelH, e, 6, 1).norm(), 0.05f) << name;
  }
  for (const char* name : {"walk_slow", "walk_fast"}) {
    const motion::MotionClip c = motion::load_reference_clip(man.dir + "/" + name + ".csv", 30.0);
    const Eigen::MatrixXf z = motion::clip_observations(c, obs);
    // The steady middle third of the clip walks forward at 0.25-0.5 m/s along the heading.
    const Eigen::Index a = z.cols() / 3, n = z.cols() / 3;
    const float v = z.block(L::kLinVelH, a, 1, n).mean();
    EXPECT_GT(v, 0.2f) << name;
    EXPECT_LT(v, 0.5f) << name;
    EXPECT_LT(std::abs(z.block(L::kLinVelH + 1, a, 1, n).mean()), 0.02f) << name;
    // Legs alternate: the left-right foot x difference changes sign.
    const Eigen::VectorXf dx = (z.block(L::kKeyBodies + 6, a, 1, n) - z.block(L::kKeyBodies + 9, a, 1, n)).transpose();
    EXPECT_GT(dx.maxCoeff(), 0.05f) << name;
    EXPECT_LT(dx.minCoeff(), -0.05f) << name;
  }
}

TEST(MotionAuthoredClips, ShippedManifestFeedsEveryBranch) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  const motion::ReferenceMotionSet set(motion::load_manifest(motion_manifest_path()), obs);
  for (int b = 0; b < motion::kNumAmpBranches; ++b) {
    motion::WindowSampler s(set, static_cast<motion::AmpBranch>(b), 5);
    EXPECT_GT(s.num_windows(), 200) << b;
    std::vector<float> buf(static_cast<size_t>(16 * s.sample_dim()));
    s.sample(16, buf.data());
    for (float v : buf) ASSERT_TRUE(std::isfinite(v));
  }
  EXPECT_EQ(set.manifest().horizon, (std::array<int, 3>{1, 5, 10}));
  // The gait branch sees locomotion and transitions but no lying frames.
  for (int id : set.segments_for(motion::AmpBranch::kGait))
    EXPECT_NE(set.segments()[static_cast<size_t>(id)].tag, motion::ClipTag::kRecovery);
}

}  // namespace
