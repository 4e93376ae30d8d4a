// The shipped default clips (examples/data/motions, written by author_clips): joint limits, ground
// contact in every frame, the manifest's branches, and the walk's speed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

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
  struct Expect {
    const char* name;
    float vx_lo, vx_hi, vy_lo, vy_hi, wz_lo, wz_hi;
  };
  for (const Expect& e : {Expect{"walk_slow", 0.2f, 0.5f, -0.04f, 0.04f, -0.05f, 0.05f},
                          Expect{"walk_fast", 0.25f, 0.5f, -0.04f, 0.04f, -0.05f, 0.05f},
                          Expect{"walk_turn", 0.2f, 0.4f, -0.05f, 0.05f, 0.25f, 0.4f},
                          Expect{"walk_back", -0.3f, -0.1f, -0.04f, 0.04f, -0.05f, 0.05f},
                          Expect{"walk_side", -0.04f, 0.04f, 0.08f, 0.16f, -0.05f, 0.05f}}) {
    const motion::MotionClip c = motion::load_reference_clip(man.dir + "/" + e.name + ".csv", 30.0);
    const Eigen::MatrixXf z = motion::clip_observations(c, obs);
    // The steady middle third of the clip: mean heading-frame velocities as authored (the lateral
    // sway does not average out exactly over a non-integer number of cycles).
    const Eigen::Index a = z.cols() / 3, n = z.cols() / 3;
    const float vx = z.block(L::kLinVelH, a, 1, n).mean(), vy = z.block(L::kLinVelH + 1, a, 1, n).mean();
    const float wz = z.block(L::kAngVelH + 2, a, 1, n).mean();
    EXPECT_GT(vx, e.vx_lo) << e.name;
    EXPECT_LT(vx, e.vx_hi) << e.name;
    EXPECT_GT(vy, e.vy_lo) << e.name;
    EXPECT_LT(vy, e.vy_hi) << e.name;
    EXPECT_GT(wz, e.wz_lo) << e.name;
    EXPECT_LT(wz, e.wz_hi) << e.name;
    // Feet alternate: the swing foot leaves the ground (foot key bodies rise above the standing
    // level by > 3 cm, one foot at a time).
    const Eigen::VectorXf zl = z.block(L::kKeyBodies + 8, a, 1, n).transpose();
    const Eigen::VectorXf zr = z.block(L::kKeyBodies + 11, a, 1, n).transpose();
    const Eigen::VectorXf h = z.block(L::kHeight, a, 1, n).transpose();
    EXPECT_GT((zl + h).maxCoeff(), 0.03f) << e.name;
    EXPECT_GT((zr + h).maxCoeff(), 0.03f) << e.name;
    EXPECT_LT((zl + h).cwiseMin(zr + h).maxCoeff(), 0.005f) << e.name;  // never both feet in the air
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

/// Mean root height and mean knee angle (both knees) over the frames of a clip CSV (root x y z,
/// quaternion x y z w, 29 joints in motor order; '#' lines are comments), read by hand.
std::pair<double, double> mean_height_and_knee(const std::string& csv) {
  std::ifstream f(csv);
  std::string line;
  double z = 0, knee = 0;
  int n = 0;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    if (v.size() != 36) ADD_FAILURE() << csv << ": " << v.size() << " columns";
    if (v.size() != 36) return {NAN, NAN};
    z += v[2];
    knee += 0.5 * (v[7 + 3] + v[7 + 9]);
    ++n;
  }
  EXPECT_GT(n, 0) << csv;
  return {z / n, knee / n};
}

TEST(MotionOwnClips, BothOwnManifestsFeedEveryBranchAndTheOwnWalksStandWhereTheRobotStands) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  const std::string own = std::string(UNIRELO_MOTION_DATA_DIR_DEFAULT) + "/../motions_own";
  for (const char* name : {"manifest.txt", "manifest_walks.txt"}) {
    const motion::Manifest man = motion::load_manifest(own + "/" + name);
    const motion::ReferenceMotionSet set(man, obs);
    for (int b = 0; b < motion::kNumAmpBranches; ++b) {
      motion::WindowSampler s(set, static_cast<motion::AmpBranch>(b), 5);
      EXPECT_GT(s.num_windows(), 200) << name << " branch " << b;
    }
    for (int id : set.segments_for(motion::AmpBranch::kGait))
      EXPECT_NE(set.segments()[static_cast<size_t>(id)].tag, motion::ClipTag::kRecovery) << name;
    int walks = 0;
    for (const auto& c : man.clips) {
      if (c.tag != motion::ClipTag::kLocomotion) continue;
      ++walks;
      const bool authored = c.file.rfind("../motions/", 0) == 0;
      EXPECT_EQ(authored, std::string(name) == "manifest.txt") << name << ": " << c.file;
      // The viability terms' flat knee interval is [0.1, 0.6] rad (unirelo/feasibility.hpp): the
      // own walks stand inside it, at the robot's pelvis height; the authored ones crouch outside.
      const auto [z, knee] = mean_height_and_knee(man.dir + "/" + c.file);
      if (authored) {
        EXPECT_LT(z, 0.75) << c.file;
        EXPECT_GT(knee, 0.6) << c.file;
      } else {
        EXPECT_GT(z, 0.76) << c.file;
        EXPECT_LT(z, 0.82) << c.file;
        EXPECT_GT(knee, 0.1) << c.file;
        EXPECT_LT(knee, 0.6) << c.file;
      }
    }
    EXPECT_EQ(walks, std::string(name) == "manifest.txt" ? 5 : 7) << name;
  }
}

}  // namespace
