// Clip loading, resampling and finite-difference velocities.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "motion/clip.hpp"
#include "motion_test_util.hpp"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// A clip sampled from analytic functions of time.
motion::MotionClip motion_sampled(int frames, double fps, const std::function<Vector3d(double)>& p,
                                  const std::function<Quaterniond(double)>& r,
                                  const std::function<double(int, double)>& q) {
  motion::MotionClip c;
  c.name = "analytic";
  c.fps = fps;
  c.resize(frames);
  for (int k = 0; k < frames; ++k) {
    const double t = k / fps;
    c.p_WR.col(k) = p(t);
    c.quat_WR.col(k) = r(t).coeffs();
    for (int j = 0; j < motion::kNumJoints; ++j) c.q(j, k) = q(j, t);
  }
  return c;
}

const Vector3d kAxis = Vector3d(0.3, -0.5, 0.8).normalized();

TEST(MotionClip, ResamplingIsExactOnLinearSignals) {
  // Root and joints linear in time, root rotating at a constant rate about a fixed axis: linear
  // interpolation and slerp reproduce them exactly at every 50 Hz instant.
  const auto p = [](double t) { return Vector3d(0.1 + 0.4 * t, -0.2 * t, 0.75 - 0.05 * t); };
  const auto r = [](double t) { return Quaterniond(Eigen::AngleAxisd(0.2 + 0.9 * t, kAxis)); };
  const auto q = [](int j, double t) { return 0.01 * j - (0.5 - 0.03 * j) * t; };
  const motion::MotionClip src = motion_sampled(91, 30.0, p, r, q);  // 3 s
  const motion::MotionClip out = motion::resample(src, 50.0);
  ASSERT_EQ(out.num_frames(), 151);
  EXPECT_DOUBLE_EQ(out.fps, 50.0);
  for (int k = 0; k < out.num_frames(); ++k) {
    const double t = k / 50.0;
    EXPECT_LT((out.p_WR.col(k) - p(t)).norm(), 1e-12) << k;
    EXPECT_LT(out.orientation(k).angularDistance(r(t)), 1e-9) << k;
    for (int j = 0; j < motion::kNumJoints; ++j) EXPECT_NEAR(out.q(j, k), q(j, t), 1e-12);
  }
  // Non-multiple durations end at the last grid instant inside the clip: 1 s + 1/30 s → 51 frames.
  EXPECT_EQ(motion::resample(motion_sampled(32, 30.0, p, r, q), 50.0).num_frames(), 52);
  EXPECT_EQ(motion::resample(motion_sampled(1, 30.0, p, r, q), 50.0).num_frames(), 1);
  EXPECT_THROW((void)motion::resample(src, 0.0), std::invalid_argument);
}

TEST(MotionClip, FiniteDifferenceVelocitiesMatchAnalyticDerivatives) {
  // p = (sin t, t², cos 2t); R = Rz(a t) Ry(b t) so ω_W = a e_z + Rz(a t) b e_y; q_j = sin(t + j).
  const double a = 0.8, b = -1.3;
  const auto p = [](double t) { return Vector3d(std::sin(t), t * t, std::cos(2 * t)); };
  const auto r = [&](double t) {
    return Quaterniond(Eigen::AngleAxisd(a * t, Vector3d::UnitZ()) * Eigen::AngleAxisd(b * t, Vector3d::UnitY()));
  };
  const auto q = [](int j, double t) { return std::sin(t + j); };
  motion::MotionClip c = motion_sampled(101, 50.0, p, r, q);
  motion::finite_difference_velocities(c);
  const double dt = 0.02;
  for (int k = 0; k < c.num_frames(); ++k) {
    const double t = k * dt;
    const Vector3d v(std::cos(t), 2 * t, -2 * std::sin(2 * t));
    const Vector3d w = a * Vector3d::UnitZ() + Eigen::AngleAxisd(a * t, Vector3d::UnitZ()) * (b * Vector3d::UnitY());
    const bool end = k == 0 || k == c.num_frames() - 1;
    // Central differences: error ≈ f'''Δt²/6 (≤ 8·4e-4/6 here); one-sided: ≈ f''Δt/2.
    const double tol = end ? 0.05 : 1e-3;
    EXPECT_LT((c.v_WR.col(k) - v).norm(), tol) << k;
    EXPECT_LT((c.w_WR.col(k) - w).norm(), tol) << k;
    for (int j = 0; j < motion::kNumJoints; ++j) EXPECT_NEAR(c.qd(j, k), std::cos(t + j), tol);
  }
  // The interior error shrinks quadratically: halve Δt → about a quarter of the error.
  motion::MotionClip fine = motion_sampled(201, 100.0, p, r, q);
  motion::finite_difference_velocities(fine);
  const double e1 = std::abs(c.v_WR(2, 50) + 2 * std::sin(2 * 1.0));
  const double e2 = std::abs(fine.v_WR(2, 100) + 2 * std::sin(2 * 1.0));
  EXPECT_NEAR(e1 / e2, 4.0, 0.2);
}

TEST(MotionClip, QuaternionSignFlipsDoNotCorruptVelocities) {
  const auto r = [](double t) { return Quaterniond(Eigen::AngleAxisd(0.5 * t, Vector3d::UnitX())); };
  motion::MotionClip c = motion_sampled(30, 30.0, [](double) { return Vector3d::Zero(); }, r, [](int, double) { return 0.0; });
  motion_test::TempDir tmp;
  // Write with every other quaternion negated (the same rotation); the loader restores continuity.
  for (int k = 1; k < c.num_frames(); k += 2) c.quat_WR.col(k) = -c.quat_WR.col(k);
  const std::string path = (tmp.path / "flip.csv").string();
  motion::write_lafan_g1_csv(c, path);
  const motion::MotionClip loaded = motion::load_reference_clip(path, 30.0, 50.0);
  for (int k = 0; k < loaded.num_frames(); ++k) EXPECT_LT((loaded.w_WR.col(k) - Vector3d(0.5, 0, 0)).norm(), 1e-4) << k;  // 6-decimal CSV rounding
}

TEST(MotionClip, WriteThenLoadRoundTrips) {
  motion::MotionClip c = motion_sampled(
      12, 30.0, [](double t) { return Vector3d(t, 2 * t, 0.7); },
      [](double t) { return Quaterniond(Eigen::AngleAxisd(t, kAxis)); }, [](int j, double t) { return 0.02 * j * t; });
  motion_test::TempDir tmp;
  const std::string path = (tmp.path / "walk_a.csv").string();
  motion::write_lafan_g1_csv(c, path);
  const motion::MotionClip l = motion::load_lafan_g1_csv(path, 30.0);
  EXPECT_EQ(l.name, "walk_a");
  ASSERT_EQ(l.num_frames(), 12);
  EXPECT_LT((l.p_WR - c.p_WR).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((l.quat_WR - c.quat_WR).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_LT((l.q - c.q).cwiseAbs().maxCoeff(), 1e-6);
}

std::string motion_row(double qw = 1.0, const std::string& replace_col10 = "") {
  std::ostringstream os;
  os << "0,0,0.79,0,0," << "0," << qw;
  for (int j = 0; j < motion::kNumJoints; ++j) os << "," << (j == 2 && !replace_col10.empty() ? replace_col10 : "0.1");
  return os.str();
}

// Expects load to throw a runtime_error whose message contains every fragment.
void motion_expect_error(const std::string& path, std::initializer_list<std::string> fragments) {
  try {
    (void)motion::load_lafan_g1_csv(path, 30.0);
    ADD_FAILURE() << "no throw for " << path;
  } catch (const std::runtime_error& e) {
    for (const std::string& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what() << " / " << f;
  }
}

TEST(MotionClip, LoaderReportsFileLineColumnAndValue) {
  motion_test::TempDir tmp;
  const std::string good = motion_row();
  // Line 3 lacks its last column.
  std::string short_row = good.substr(0, good.rfind(','));
  const std::string p1 = tmp.write("short.csv", good + "\n" + good + "\n" + short_row + "\n");
  motion_expect_error(p1, {"short.csv:3:", "expected 36 columns, found 35"});
  // Line 2 (after a comment line) has a word in column 10 (joint 2).
  const std::string p2 = tmp.write("word.csv", "# comment\n" + motion_row(1.0, "abc") + "\n");
  motion_expect_error(p2, {"word.csv:2:", "column 10", "'abc'"});
  // NaN in column 10 of line 1; 'inf' likewise.
  motion_expect_error(tmp.write("nan.csv", motion_row(1.0, "nan") + "\n"), {"nan.csv:1:", "column 10", "non-finite", "nan"});
  motion_expect_error(tmp.write("inf.csv", good + "\n" + motion_row(1.0, "-inf") + "\n"), {"inf.csv:2:", "column 10"});
  // Non-unit quaternion on line 2: norm 1.5.
  motion_expect_error(tmp.write("quat.csv", good + "\n" + motion_row(1.5) + "\n"), {"quat.csv:2:", "column 4", "norm 1.5"});
  // A trailing comma is an extra (empty) column; an empty cell is not a number.
  motion_expect_error(tmp.write("extra.csv", good + ",\n"), {"extra.csv:1:", "found 37"});
  std::string empty_cell = good;
  empty_cell.replace(empty_cell.find("0.79"), 4, " ");
  motion_expect_error(tmp.write("empty.csv", empty_cell + "\n"), {"empty.csv:1:", "column 3"});
  motion_expect_error(tmp.write("none.csv", "\n# only comments\n"), {"none.csv", "no data rows"});
  EXPECT_THROW((void)motion::load_lafan_g1_csv((tmp.path / "missing.csv").string(), 30.0), std::runtime_error);
  // Slightly non-unit quaternions are accepted and normalized; spaces and CRLF are tolerated.
  std::string spaced = motion_row(1.004);
  for (size_t i = spaced.find(','); i != std::string::npos; i = spaced.find(',', i + 2)) spaced.insert(i + 1, " ");
  const motion::MotionClip ok = motion::load_lafan_g1_csv(tmp.write("ok.csv", spaced + "\r\n" + good + "\r\n"), 30.0);
  ASSERT_EQ(ok.num_frames(), 2);
  EXPECT_NEAR(ok.quat_WR.col(0).norm(), 1.0, 1e-12);
  EXPECT_NEAR(ok.q(5, 1), 0.1, 1e-15);
}

TEST(MotionClip, AbsurdValuesAreRejectedWithFileLineColumnAndValue) {
  motion_test::TempDir tmp;
  const std::string good = motion_row();
  const auto error_of = [&](const std::string& name, const std::string& text) -> std::string {
    try {
      (void)motion::load_lafan_g1_csv(tmp.write(name, text), 30.0);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string dir = tmp.path.string();
  // a cell of 1e300 once made every discriminator step skip silently
  EXPECT_EQ(error_of("big.csv", good + "\n" + motion_row(1.0, "1e300") + "\n"),
            dir + "/big.csv:2: column 10: joint angle 1e300 outside [-3.14159, 3.14159] rad");
  EXPECT_EQ(error_of("wrap.csv", motion_row(1.0, "-3.2") + "\n"),
            dir + "/wrap.csv:1: column 10: joint angle -3.2 outside [-3.14159, 3.14159] rad");
  std::string far = good;
  far.replace(0, 1, "5e3");
  EXPECT_EQ(error_of("far.csv", far + "\n"), dir + "/far.csv:1: column 1: root position 5e3 outside [-1000, 1000] m");
  EXPECT_EQ(error_of("edge.csv", motion_row(1.0, "3.14159") + "\n"), "(no error)");
  // not a regular file; a rate outside the accepted band
  try {
    (void)motion::load_lafan_g1_csv(dir, 30.0);
    ADD_FAILURE() << "a directory was read as a clip";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": not a regular file");
  }
  EXPECT_THROW((void)motion::load_lafan_g1_csv(tmp.write("ok.csv", good + "\n"), 1e-6), std::invalid_argument);
}

TEST(MotionClip, ResampleRefusesAFrameCountBeyondTheCap) {
  motion::MotionClip c;
  c.name = "long";
  c.fps = 1.0;
  c.resize(2000);  // 1999 s
  try {
    (void)motion::resample(c, 1000.0);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "motion::resample: clip 'long' would have 1999001.000000 frames at 1000.000000 Hz (more than 600000)");
  }
}

}  // namespace
