// posture_cost.hpp — the joint-space posture costs of the reward aids (reward.free_joint_weight,
// reward.upper_posture, reward.upper_velocity), on the G1's 29 joints in motor order.
//
// The first two are sums of squared joint offsets over a fixed joint set, and read only q:
// - the free joints are the ones the reference clips hold at 0 and whose default angle is 0 (hip
//   yaw, waist yaw and roll, shoulder yaw, the six wrist joints): Σ q_j²;
// - the upper body is the waist and both arms (motor indices 12–28): Σ (q_j − q̄_j)², q̄ the default
//   pose (g1_common::kDefaultAngles) or reward.upper_pose. The legs are shaped by the gait terms;
//   the upper body has no task of its own while walking, and a free upper body swings and twists
//   the pelvis at the step frequency (docs/recipe.md, run 7c: ω_z ±1 rad/s).
// The third reads q̇: Σ q̇_j² over the same waist and arms, capped (run 9 at 12 M walked with 68
// rad²/s² there, 2.6 times its legs', while the positions stayed within ±0.2 rad).
// A state that is not the G1's 29 joints, or whose sum is not finite, costs 0.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "g1_common/joint_names.hpp"

namespace trainer {

inline constexpr int kUpperBodyFirst = 12;  ///< waist_yaw_joint; 12–14 waist, 15–21 left arm, 22–28 right arm

/// Whether motor index j is a free joint (held at 0 by the clips, default 0). The names are read once.
inline bool is_free_joint(int j) {
  static const std::array<bool, g1_common::kNumJoints> mask = [] {
    std::array<bool, g1_common::kNumJoints> m{};
    for (int k = 0; k < g1_common::kNumJoints; ++k) {
      const std::string_view n = g1_common::kJointNames[static_cast<std::size_t>(k)];
      m[static_cast<std::size_t>(k)] = n.find("hip_yaw") != std::string_view::npos || n == "waist_yaw_joint" ||
                                       n == "waist_roll_joint" || n.find("shoulder_yaw") != std::string_view::npos ||
                                       n.find("wrist") != std::string_view::npos;
    }
    return m;
  }();
  return j >= 0 && j < g1_common::kNumJoints && mask[static_cast<std::size_t>(j)];
}

/// Σ q_j² over the free joints [rad²].
inline double free_joint_sq(const double* q, int num_joints) {
  if (q == nullptr || num_joints != g1_common::kNumJoints) return 0.0;
  double sum = 0;
  for (int j = 0; j < num_joints; ++j)
    if (is_free_joint(j)) sum += q[j] * q[j];
  return std::isfinite(sum) ? sum : 0.0;
}

inline constexpr int kUpperBodyJoints = g1_common::kNumJoints - kUpperBodyFirst;  ///< 17
using UpperPose = std::array<double, kUpperBodyJoints>;

/// The default pose of the waist and arms (motor indices 12–28).
inline UpperPose default_upper_pose() {
  UpperPose p{};
  for (int j = 0; j < kUpperBodyJoints; ++j) p[static_cast<std::size_t>(j)] = g1_common::kDefaultAngles[static_cast<std::size_t>(kUpperBodyFirst + j)];
  return p;
}

/// Σ (q_j − q̄_j)² over the waist and arms (motor indices 12–28) [rad²], q̄ = `target` (the
/// default pose when omitted).
inline double upper_posture_sq(const double* q, int num_joints, const UpperPose& target = default_upper_pose()) {
  if (q == nullptr || num_joints != g1_common::kNumJoints) return 0.0;
  double sum = 0;
  for (int j = kUpperBodyFirst; j < num_joints; ++j) {
    const double d = q[j] - target[static_cast<std::size_t>(j - kUpperBodyFirst)];
    sum += d * d;
  }
  return std::isfinite(sum) ? sum : 0.0;
}

inline constexpr double kUpperVelocityCap = 400.0;  ///< [rad²/s²]: 17 joints at ~4.9 rad/s rms

/// min(Σ q̇_j², kUpperVelocityCap) over the waist and arms (motor indices 12–28) [rad²/s²]. The
/// cap keeps a flailing fall, while α still holds, from dwarfing every other term.
inline double upper_velocity_sq(const double* qd, int num_joints) {
  if (qd == nullptr || num_joints != g1_common::kNumJoints) return 0.0;
  double sum = 0;
  for (int j = kUpperBodyFirst; j < num_joints; ++j) sum += qd[j] * qd[j];
  return std::isfinite(sum) ? std::min(sum, kUpperVelocityCap) : 0.0;
}

}  // namespace trainer
