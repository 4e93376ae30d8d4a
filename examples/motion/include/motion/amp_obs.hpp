// motion/amp_obs.hpp — the AMP observation z_t (one frame) that all three discriminators read
// (Sec. III-B, Eqs. (2)-(4): Φ_i(z_{t−H_i+1:t})). ONE definition for the policy side (simulator
// signals) and the reference side (clips). Slices are documented in docs/motions.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "motion/kinematics.hpp"
#include "unirelo/state.hpp"

namespace motion {

/// Layout of z (offsets into the D-vector).
struct AmpObsLayout {
  static constexpr int kJointPos = 0;      ///< q, 29 [rad], motor order.
  static constexpr int kJointVel = 29;     ///< q̇, 29 [rad/s].
  static constexpr int kHeight = 58;       ///< terrain-relative root height along n_W, 1 [m].
  static constexpr int kLinVelH = 59;      ///< R_WHᵀ v_WR, 3 [m/s].
  static constexpr int kAngVelH = 62;      ///< R_WHᵀ ω_WR, 3 [rad/s].
  static constexpr int kGravityB = 65;     ///< R_WBᵀ ĝ_W (unit gravity direction in the base frame), 3.
  static constexpr int kKeyBodies = 68;    ///< R_WHᵀ (p_WK − p_WR) for the 5 key bodies, 15 [m].
  static constexpr int kDim = 83;
};
inline constexpr int kAmpObsDim = AmpObsLayout::kDim;
inline constexpr int kNumKeyBodies = 5;

/// Name of feature d of z for reports: "q.<joint>" / "qd.<joint>" (URDF joint name without
/// "_joint"), "height", "v_H.x|y|z", "w_H.x|y|z", "g_B.x|y|z", "key.<body>.x|y|z" (left_hand,
/// right_hand, left_foot, right_foot, head); "f<d>" outside [0, kDim).
[[nodiscard]] std::string amp_feature_name(int d);

/// A point fixed in a link, used as a key body.
struct KeyBody {
  std::string link;
  Eigen::Vector3d p_L = Eigen::Vector3d::Zero();
};

/// Default key bodies, in z order: left hand, right hand, left foot, right foot, head.
/// Hands: wrist_yaw link + (0.095, 0, 0) (palm centre); feet: ankle_roll link + (0.035, 0, −0.035)
/// (sole centre); head: torso_link + (0.0092, 0.0003, 0.406). Same points as the model's site_* frames.
[[nodiscard]] std::array<KeyBody, kNumKeyBodies> default_key_bodies(const Kinematics& kin);

/// The raw state of one frame. All vectors in world W (z-up) unless named otherwise.
struct AmpFrame {
  Eigen::Vector3d p_WR = Eigen::Vector3d::Zero();              ///< root (pelvis) position.
  Eigen::Quaterniond q_WR = Eigen::Quaterniond::Identity();    ///< root orientation (R_WB).
  Eigen::Vector3d v_WR = Eigen::Vector3d::Zero();              ///< root linear velocity.
  Eigen::Vector3d w_WR = Eigen::Vector3d::Zero();              ///< root angular velocity.
  const double* q = nullptr;                                   ///< 29 joint angles, motor order.
  const double* qd = nullptr;                                  ///< 29 joint velocities.
  double terrain_height = 0.0;   ///< terrain surface height z at the root's (x, y) [m]; 0 for clips.
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();              ///< local terrain normal (unit, out of the ground).
  /// If finite, the terrain-relative root height slice is this value (e.g. a simulator's exact
  /// distance to the surface, StepSignals::h) instead of n_z (p_z − terrain_height).
  double height = std::numeric_limits<double>::quiet_NaN();
};

/// An AmpFrame from the privileged step signals of the policy side: R_WB, v_WR, w_WR, n_W and h are
/// taken from `s`; q and q̇ are copied into the caller's buffers (which the frame then points to).
/// The root position is irrelevant to z once the height is given (p_WR stays 0).
/// @throws std::invalid_argument if s.num_joints != 29 or q/qd are null.
template <typename Scalar>
[[nodiscard]] AmpFrame amp_frame_from_signals(const unirelo::StepSignals<Scalar>& s,
                                              std::array<double, kNumJoints>& q_buf,
                                              std::array<double, kNumJoints>& qd_buf) {
  UNIRELO_THROW_UNLESS(s.num_joints == kNumJoints && s.q != nullptr && s.qd != nullptr,
                       "num_joints =", s.num_joints);
  AmpFrame f;
  for (int j = 0; j < kNumJoints; ++j) {
    q_buf[static_cast<size_t>(j)] = static_cast<double>(s.q[j]);
    qd_buf[static_cast<size_t>(j)] = static_cast<double>(s.qd[j]);
  }
  const Eigen::Matrix3d R_WB = s.R_WB.template cast<double>();
  f.q_WR = Eigen::Quaterniond(R_WB);
  f.v_WR = s.v_WR.template cast<double>();
  f.w_WR = s.w_WR.template cast<double>();
  f.n_W = s.n_W.template cast<double>();
  f.height = static_cast<double>(s.h);
  f.q = q_buf.data();
  f.qd = qd_buf.data();
  return f;
}

/// Terrain-relative heading frame H (docs/conventions.md): columns x_H, y_H, z_H of R_WH with
/// z_H = n_W, x_H = normalized P∥ x_B (P∥ = I − n nᵀ); if that is degenerate (|P∥ x_B|² below
/// 1e-12) the fallback is P∥ e_x, then P∥ e_y. y_H = z_H × x_H. A zero/NaN n_W is replaced by e_z.
[[nodiscard]] Eigen::Matrix3d heading_frame(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& n_W);

/// Computes z (kAmpObsDim values) from an AmpFrame. Immutable, thread-safe; `compute` uses a
/// caller-owned FK workspace and does not allocate when the workspace comes from
/// kinematics().make_result(). Only the chains to the key bodies are evaluated, so after compute
/// the workspace holds valid poses for those links only.
class AmpObservation {
 public:
  /// Uses default_key_bodies(kin). Keeps a reference to `kin` (it must outlive this object).
  /// @throws std::runtime_error if a key-body link is missing.
  explicit AmpObservation(const Kinematics& kin);
  AmpObservation(const Kinematics& kin, const std::array<KeyBody, kNumKeyBodies>& key_bodies);

  /// z = [q, q̇, h, R_WHᵀ v_WR, R_WHᵀ ω_WR, R_WBᵀ (0,0,−1), R_WHᵀ (p_WK − p_WR) for K = 1..5] with
  /// h = n_z (p_z − terrain_height) = distance of the root above the local tangent plane along n_W
  /// (or frame.height if finite).
  /// `Scalar` is float or double (output precision only; the computation is in double).
  template <typename Scalar>
  void compute(const AmpFrame& frame, FkResult& workspace, Scalar* z) const;

  [[nodiscard]] const Kinematics& kinematics() const { return *kin_; }
  [[nodiscard]] const std::array<KeyBody, kNumKeyBodies>& key_bodies() const { return key_; }

 private:
  const Kinematics* kin_;
  std::array<KeyBody, kNumKeyBodies> key_;
  std::array<int, kNumKeyBodies> key_link_{};
  std::vector<char> needed_;  ///< key-body links and their ancestors (partial FK).
};

extern template void AmpObservation::compute<float>(const AmpFrame&, FkResult&, float*) const;
extern template void AmpObservation::compute<double>(const AmpFrame&, FkResult&, double*) const;

}  // namespace motion
