// motion/clip.hpp — reference clips in the LAFAN1-retargeted-to-G1 CSV layout: loading with
// row/column diagnostics, resampling (linear / slerp) and finite-difference velocities.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <iosfwd>
#include <string>

#include "motion/kinematics.hpp"

namespace motion {

/// Columns of one CSV row: root x y z [m], root quaternion x y z w (root link in world), then the
/// 29 joint angles [rad] in Unitree motor order. No header.
inline constexpr int kCsvColumns = 3 + 4 + kNumJoints;  // 36

/// Allowed | |q| − 1 | of a CSV quaternion before the row is rejected (it is normalized otherwise).
inline constexpr double kQuatNormTolerance = 1e-2;
/// Largest |root coordinate| [m] a clip row may hold (a clip is a few metres of motion).
inline constexpr double kMaxClipRootPosition = 1e3;
/// Largest |joint angle| [rad] a clip row may hold: every G1 joint range lies inside ±π.
inline constexpr double kMaxClipJointAngle = 3.141592653589793;
/// Frame rates a clip may be read or resampled at [Hz], and the most frames a clip may have
/// (10 min at 1 kHz), so a hostile rate cannot allocate without bound.
inline constexpr double kMinClipFps = 1.0;
inline constexpr double kMaxClipFps = 1000.0;
inline constexpr int kMaxClipFrames = 600000;

/// A clip sampled at a uniform rate. Column k is frame k (time k / fps).
struct MotionClip {
  std::string name;                              ///< file stem (or caller-chosen name).
  double fps = 0.0;
  Eigen::Matrix3Xd p_WR;                         ///< root position.
  Eigen::Matrix4Xd quat_WR;                      ///< root orientation, (x, y, z, w), unit, sign-continuous.
  Eigen::MatrixXd q;                             ///< 29 × T joint angles.
  Eigen::Matrix3Xd v_WR;                         ///< root linear velocity in world (after finite_difference_velocities).
  Eigen::Matrix3Xd w_WR;                         ///< root angular velocity in world.
  Eigen::MatrixXd qd;                            ///< 29 × T joint velocities.

  [[nodiscard]] int num_frames() const { return static_cast<int>(p_WR.cols()); }
  [[nodiscard]] double duration() const { return num_frames() > 1 ? (num_frames() - 1) / fps : 0.0; }
  [[nodiscard]] Eigen::Quaterniond orientation(int k) const {
    return Eigen::Quaterniond(quat_WR(3, k), quat_WR(0, k), quat_WR(1, k), quat_WR(2, k));
  }
  /// Allocates all matrices for T frames (velocities zeroed).
  void resize(int frames);
};

/// Reads a LAFAN1-G1 CSV (kCsvColumns numbers per row, comma separated, optional spaces; blank
/// lines and lines starting with '#' are skipped). Velocities are left zero.
/// @throws std::runtime_error "<file>:<line>: column <c>: ..." (1-based line and column) for a
///   wrong column count, a non-number, a non-finite value, a root coordinate beyond
///   kMaxClipRootPosition, a joint angle beyond kMaxClipJointAngle or a quaternion whose norm is off
///   by more than kQuatNormTolerance; also if the file cannot be opened, is not a regular file, has
///   no rows or more than kMaxClipFrames.
[[nodiscard]] MotionClip load_lafan_g1_csv(const std::string& path, double fps);
/// The parser behind load_lafan_g1_csv, on a stream (`path` names it in errors and gives the clip
/// name). @throws std::invalid_argument if fps is outside [kMinClipFps, kMaxClipFps], else as above.
[[nodiscard]] MotionClip read_lafan_g1_csv(std::istream& in, const std::string& path, double fps);

/// Writes `clip` in the same layout (positions and quaternions only), "%.6f"-style fixed precision.
/// @throws std::runtime_error if the file cannot be written.
void write_lafan_g1_csv(const MotionClip& clip, const std::string& path);

/// Resamples to `out_fps` on the grid t_k = k / out_fps, t_k ≤ duration: linear interpolation of
/// root position and joint angles, slerp of the root quaternion. Velocities are not resampled
/// (call finite_difference_velocities afterwards). A single-frame clip stays a single frame.
/// @throws std::invalid_argument if out_fps ≤ 0, the clip is empty or the result would exceed
///   kMaxClipFrames frames.
[[nodiscard]] MotionClip resample(const MotionClip& in, double out_fps);

/// Fills v_WR, w_WR and qd by finite differences: central (x_{k+1} − x_{k−1}) / 2Δt inside, one-sided
/// at both ends, zero for a single frame. The angular velocity is the world-frame rotation vector
/// Log(R_{k+1} R_{k−1}ᵀ) / 2Δt (one-sided: Log(R_{k+1} R_kᵀ) / Δt), quaternions taken on the short arc.
void finite_difference_velocities(MotionClip& clip);

/// load_lafan_g1_csv, then resample to `out_fps` and finite_difference_velocities.
[[nodiscard]] MotionClip load_reference_clip(const std::string& path, double source_fps, double out_fps = 50.0);

}  // namespace motion
