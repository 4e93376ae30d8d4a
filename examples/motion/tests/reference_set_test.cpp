// Manifest parsing, segments and the reference-window samplers.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "motion/reference_set.hpp"
#include "motion_test_util.hpp"

namespace {

using Eigen::Vector3d;
using L = motion::AmpObsLayout;

// A standing clip whose joint 0 encodes (clip id, time): q_0 = 0.1 id + 0.01 t, so every z frame
// tells which clip and instant it came from (z[0] = q_0).
std::string motion_write_clip(const motion_test::TempDir& tmp, const std::string& name, int id, int frames) {
  motion::MotionClip c;
  c.fps = 30.0;
  c.resize(frames);
  for (int k = 0; k < frames; ++k) {
    c.p_WR.col(k) = Vector3d(0.01 * k, 0, 0.75);
    c.quat_WR.col(k) = Eigen::Vector4d(0, 0, 0, 1);
    c.q(0, k) = 0.1 * id + 0.01 * (k / 30.0);
  }
  const std::string p = (tmp.path / name).string();
  motion::write_lafan_g1_csv(c, p);
  return p;
}

TEST(MotionReferenceSet, ManifestParsesClipsBranchesAndRate) {
  motion_test::TempDir tmp;
  const std::string m = tmp.write("manifest.txt",
                                  "# test\n"
                                  "clip a.csv recovery 30\n"
                                  "clip b.csv transition 30 10 40   # a frame range\n"
                                  "\n"
                                  "branch gait 8 locomotion\n"
                                  "rate 60\n");
  const motion::Manifest man = motion::load_manifest(m);
  ASSERT_EQ(man.clips.size(), 2u);
  EXPECT_EQ(man.clips[1].file, "b.csv");
  EXPECT_EQ(man.clips[1].tag, motion::ClipTag::kTransition);
  EXPECT_EQ(man.clips[1].first, 10);
  EXPECT_EQ(man.clips[1].last, 40);
  EXPECT_EQ(man.clips[0].last, -1);
  EXPECT_DOUBLE_EQ(man.target_fps, 60.0);
  EXPECT_EQ(man.dir, tmp.path.string());
  // The gait branch was replaced; frame and seq keep the documented defaults.
  EXPECT_EQ(man.horizon[2], 8);
  ASSERT_EQ(man.branch_tags[2].size(), 1u);
  EXPECT_EQ(man.branch_tags[2][0], motion::ClipTag::kLocomotion);
  EXPECT_EQ(man.horizon[0], 1);
  EXPECT_EQ(man.horizon[1], 5);
  EXPECT_EQ(man.branch_tags[0].size(), 2u);
}

TEST(MotionReferenceSet, ManifestErrorsNameTheLine) {
  motion_test::TempDir tmp;
  const auto expect_error = [&](const std::string& text, const std::string& fragment) {
    const std::string p = tmp.write("m.txt", text);
    try {
      (void)motion::load_manifest(p);
      ADD_FAILURE() << "no throw: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("clip a.csv recovery 30\nclip b.csv walking 30\n", "m.txt:2: unknown clip tag 'walking'");
  expect_error("clip a.csv recovery x\n", "m.txt:1: bad fps 'x'");
  expect_error("clip a.csv recovery 30 5 2\n", "m.txt:1: bad frame range");
  expect_error("clip a.csv recovery 30\nbranch run 5 recovery\n", "m.txt:2: unknown AMP branch 'run'");
  expect_error("clip a.csv recovery 30\nbranch seq 0 recovery\n", "m.txt:2: horizon 0 outside [1, 100]");
  expect_error("clip a.csv recovery 30\nframes 3\n", "m.txt:2: unknown keyword 'frames'");
  expect_error("# nothing\n", "lists no clip");
}

TEST(MotionReferenceSet, ManifestNumbersAreRangeCheckedWithTheValue) {
  motion_test::TempDir tmp;
  const auto error_of = [&](const std::string& text) -> std::string {
    const std::string p = tmp.write("m.txt", text);
    try {
      (void)motion::load_manifest(p);
    } catch (const std::runtime_error& e) {
      return std::string(e.what()).substr(p.size());  // the part after the path
    }
    return "(no error)";
  };
  // a huge rate once grew memory by GB, a tiny one was a float-to-int overflow (UB)
  EXPECT_EQ(error_of("clip a.csv recovery 30\nrate 1e7\n"), ":2: rate 1e7 outside [1, 1000] Hz");
  EXPECT_EQ(error_of("clip a.csv recovery 30\nrate 1e-300\n"), ":2: rate 1e-300 outside [1, 1000] Hz");
  EXPECT_EQ(error_of("clip a.csv recovery 0.001\n"), ":1: fps 0.001 outside [1, 1000] Hz");
  EXPECT_EQ(error_of("clip a.csv recovery 30\nbranch gait 100000 locomotion\n"), ":2: horizon 100000 outside [1, 100]");
  EXPECT_EQ(error_of("clip a.csv recovery 30\nrate 1000\nbranch gait 100 locomotion\n"), "(no error)");
  // not a regular file
  try {
    (void)motion::load_manifest(tmp.path.string());
    ADD_FAILURE() << "a directory was read as a manifest";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), tmp.path.string() + ": the motion manifest is not a regular file");
  }
}

TEST(MotionReferenceSet, WindowsHaveTheRightShapeAndNeverStraddleSegments) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  motion_test::TempDir tmp;
  motion_write_clip(tmp, "a.csv", 1, 31);   // 1 s → 51 frames at 50 Hz
  motion_write_clip(tmp, "b.csv", 2, 13);   // 0.4 s → 21 frames
  motion_write_clip(tmp, "c.csv", 3, 4);    // 0.1 s → 6 frames: too short for H = 10
  const std::string m = tmp.write("manifest.txt",
                                  "clip a.csv locomotion 30\n"
                                  "clip b.csv locomotion 30\n"
                                  "clip c.csv transition 30\n"
                                  "clip a.csv recovery 30 0 15\n");  // first half of a: 0..0.5 s → 26 frames
  const motion::ReferenceMotionSet set(motion::load_manifest(m), obs);
  ASSERT_EQ(set.segments().size(), 4u);
  EXPECT_EQ(set.segments()[0].num_frames(), 51);
  EXPECT_EQ(set.segments()[1].num_frames(), 21);
  EXPECT_EQ(set.segments()[2].num_frames(), 6);
  EXPECT_EQ(set.segments()[3].num_frames(), 26);
  EXPECT_EQ(set.segments()[3].tag, motion::ClipTag::kRecovery);
  // Default rules: gait ← locomotion + transition.
  EXPECT_EQ(set.segments_for(motion::AmpBranch::kGait), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(set.segments_for(motion::AmpBranch::kFrame), (std::vector<int>{2, 3}));

  motion::WindowSampler gait(set, motion::AmpBranch::kGait, 42);
  ASSERT_EQ(gait.horizon(), 10);
  EXPECT_EQ(gait.sample_dim(), 830);
  EXPECT_EQ(gait.num_windows(), (51 - 9) + (21 - 9));  // c holds none
  const int n = 400;
  std::vector<float> buf(static_cast<size_t>(n * gait.sample_dim()), NAN);
  std::vector<std::pair<int, int>> where;
  gait.sample(n, buf.data(), &where);
  ASSERT_EQ(where.size(), static_cast<size_t>(n));
  std::set<int> seen;
  for (int s = 0; s < n; ++s) {
    const auto [seg, start] = where[static_cast<size_t>(s)];
    seen.insert(seg);
    ASSERT_NE(seg, 2);
    ASSERT_GE(start, 0);
    ASSERT_LE(start + 10, set.segments()[static_cast<size_t>(seg)].num_frames());
    const float* w = buf.data() + static_cast<size_t>(s * gait.sample_dim());
    const int id = static_cast<int>(std::lround(w[0] / 0.1f - 0.0));
    for (int h = 0; h < 10; ++h) {
      const float* frame = w + h * motion::kAmpObsDim;
      // Same clip for all 10 frames, consecutive 50 Hz instants, oldest first.
      const double t = (start + h) / 50.0;
      EXPECT_NEAR(frame[L::kJointPos], 0.1 * (seg + 1) + 0.01 * t, 1e-6) << s << " " << h;
      EXPECT_EQ(static_cast<int>(std::lround((frame[L::kJointPos] - 0.01 * t) / 0.1)), id);
      for (int d = 0; d < motion::kAmpObsDim; ++d)
        ASSERT_EQ(frame[d], set.segments()[static_cast<size_t>(seg)].z(d, start + h));
    }
  }
  EXPECT_EQ(seen, (std::set<int>{0, 1}));
  // Window counts make the pick uniform over windows: segment 0 holds 42 of 54.
  const double share0 = static_cast<double>(std::count_if(where.begin(), where.end(), [](auto p) { return p.first == 0; })) / n;
  EXPECT_NEAR(share0, 42.0 / 54.0, 0.07);

  // Same seed → same windows; different seed → different windows.
  motion::WindowSampler again(set, motion::AmpBranch::kGait, 42), other(set, motion::AmpBranch::kGait, 43);
  std::vector<std::pair<int, int>> w2, w3;
  std::vector<float> b2(buf.size()), b3(buf.size());
  again.sample(n, b2.data(), &w2);
  other.sample(n, b3.data(), &w3);
  EXPECT_EQ(w2, where);
  EXPECT_NE(w3, where);

  // Frame branch: H = 1, D floats per sample.
  motion::WindowSampler frame(set, motion::AmpBranch::kFrame, 1);
  EXPECT_EQ(frame.sample_dim(), motion::kAmpObsDim);
  EXPECT_EQ(frame.num_windows(), 6 + 26);
  // No window long enough / bad arguments.
  EXPECT_THROW(motion::WindowSampler(set, std::vector<int>{2}, 10, 0), std::invalid_argument);
  EXPECT_THROW(motion::WindowSampler(set, std::vector<int>{0}, 0, 0), std::invalid_argument);
  EXPECT_THROW(motion::WindowSampler(set, std::vector<int>{9}, 1, 0), std::invalid_argument);
}

TEST(MotionReferenceSet, ReferenceVelocitiesReachZ) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  motion_test::TempDir tmp;
  motion_write_clip(tmp, "a.csv", 1, 31);  // root moves 0.01 m per source frame = 0.3 m/s along x
  const motion::ReferenceMotionSet set(motion::load_manifest(tmp.write("m.txt", "clip a.csv locomotion 30\n")), obs);
  const Eigen::MatrixXf& z = set.segments()[0].z;
  for (int k = 0; k < z.cols(); ++k) {
    EXPECT_NEAR(z(L::kLinVelH, k), 0.3, 1e-4) << k;
    EXPECT_NEAR(z(L::kHeight, k), 0.75, 1e-6);
    EXPECT_NEAR(z(L::kJointVel, k), 0.01, 1e-4);
  }
}

TEST(MotionReferenceSet, BadRangeAndMissingFileThrow) {
  MOTION_REQUIRE_MODEL(kin);
  const motion::AmpObservation obs(*kin);
  motion_test::TempDir tmp;
  motion_write_clip(tmp, "a.csv", 1, 31);
  EXPECT_THROW(motion::ReferenceMotionSet(motion::load_manifest(tmp.write("m1.txt", "clip a.csv recovery 30 10 31\n")), obs),
               std::runtime_error);
  EXPECT_THROW(motion::ReferenceMotionSet(motion::load_manifest(tmp.write("m2.txt", "clip zz.csv recovery 30\n")), obs),
               std::runtime_error);
}

}  // namespace
