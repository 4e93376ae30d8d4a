// gait_reference.hpp — the gait clock's joint-space swing reference (reward.gait_joint_ref, an aid).
//
// humanoid-gym's `joint_pos` term, on the G1's legs and our clock: while a leg is in its swing
// phase its reference bends hip pitch, knee and ankle pitch by (−A, +2A, −A)·b, b a half-sine bump
// over the swing, so the shank turns by A and the sole stays parallel to the ground; in stance the
// reference is the default pose, or with reward.gait_stance_pose another stance for the three pitch
// joints of both legs (e.g. the reference walks' bent knees). The pay, exp(−2d) − 0.2·min(d, 0.5) with d the Euclidean distance
// of the 12 leg joints to the reference [rad], is dense in joint space: unlike the contact terms,
// which pay only once a foot is off the ground, every degree of knee bend in the swing phase pays,
// so a standing policy has a gradient toward lifting its feet in turn (docs/parameters.md).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "g1_common/joint_names.hpp"
#include "trainer/config.hpp"

namespace trainer {

/// The reference's shape: amplitude A [rad], the stance share of the cycle and the right leg's
/// phase lag [cycles] (the clock terms' reward.gait_stance and reward.gait_offset).
struct SwingReference {
  double amplitude = 0.35;
  double stance = 0.55;
  double offset = 0.5;
  /// Hip pitch, knee and ankle pitch of both legs in stance [rad] (the default pose's).
  std::array<double, 3> stance_pose{g1_common::kDefaultAngles[0], g1_common::kDefaultAngles[3], g1_common::kDefaultAngles[4]};
};

/// The reference at amplitude A with the clock terms' stance share and phase lag
/// (reward.gait_stance, reward.gait_offset) and reward.gait_stance_pose (empty: the default pose):
/// the one shape the reward, the feed-forward and the PPO term all use.
inline SwingReference swing_reference(const RewardConfig& reward, double amplitude) {
  SwingReference r{amplitude, reward.gait_stance, reward.gait_offset};
  if (reward.gait_stance_pose.size() == 3) std::copy(reward.gait_stance_pose.begin(), reward.gait_stance_pose.end(), r.stance_pose.begin());
  return r;
}

inline constexpr int kLegJoints = 12;  ///< motor indices 0–5 left leg, 6–11 right leg

/// The swing bump of leg f (0 left, 1 right) at clock phase φ ∈ [0, 1): 0 in stance, else
/// sin(π (ℓ − stance) / (1 − stance)) with ℓ = (φ + f·offset) mod 1.
inline double swing_bump(double phase, int f, const SwingReference& r) {
  double leg = phase + f * r.offset;
  leg -= std::floor(leg);
  if (leg < r.stance) return 0.0;
  return std::sin(M_PI * (leg - r.stance) / (1.0 - r.stance));
}

/// The 12 leg joints' reference angles at phase φ [rad, motor order].
inline std::array<double, kLegJoints> leg_reference(double phase, const SwingReference& r) {
  std::array<double, kLegJoints> q{};
  for (int j = 0; j < kLegJoints; ++j) q[static_cast<std::size_t>(j)] = g1_common::kDefaultAngles[static_cast<std::size_t>(j)];
  for (int f = 0; f < 2; ++f) {
    const double b = r.amplitude * swing_bump(phase, f, r);
    q[static_cast<std::size_t>(6 * f + 0)] = r.stance_pose[0] - b;      // hip pitch: thigh forward
    q[static_cast<std::size_t>(6 * f + 3)] = r.stance_pose[1] + 2 * b;  // knee: bend
    q[static_cast<std::size_t>(6 * f + 4)] = r.stance_pose[2] - b;      // ankle pitch: sole level
  }
  return q;
}

/// The reference's departure from the default pose, leg_reference(φ) − default, for the 12 leg
/// joints (in stance the stance pose's offset); all 0 while the clock is idle (φ outside [0, 1)). env.gait_feedforward adds it to the
/// PD targets during training.
inline std::array<double, kLegJoints> leg_offsets(double phase, const SwingReference& r) {
  std::array<double, kLegJoints> d{};
  if (!(phase >= 0 && phase < 1)) return d;
  const auto q = leg_reference(phase, r);
  for (int j = 0; j < kLegJoints; ++j)
    d[static_cast<std::size_t>(j)] = q[static_cast<std::size_t>(j)] - g1_common::kDefaultAngles[static_cast<std::size_t>(j)];
  return d;
}

/// The unweighted pay exp(−2d) − 0.2·min(d, 0.5) ∈ [−0.1, 1] of joint angles q (the G1's 29, motor
/// order) against leg_reference(φ); 0 while the clock is idle (φ outside [0, 1)) or for a state
/// that is not the G1's 29 joints or not finite.
inline double joint_reference_pay(const double* q, int num_joints, double phase, const SwingReference& r) {
  if (q == nullptr || num_joints != g1_common::kNumJoints || !(phase >= 0 && phase < 1)) return 0.0;
  const auto ref = leg_reference(phase, r);
  double d2 = 0;
  for (int j = 0; j < kLegJoints; ++j) {
    const double e = q[j] - ref[static_cast<std::size_t>(j)];
    d2 += e * e;
  }
  if (!std::isfinite(d2)) return 0.0;
  const double d = std::sqrt(d2);
  return std::exp(-2.0 * d) - 0.2 * std::min(d, 0.5);
}

/// The weight of one sample in ppo.gait_bc's term: its α clamped to [0, 1] under ppo.gait_bc_alpha
/// (a non-finite α weighs 0), else 1; and 0 for an episode that gets no walking aids
/// (env.walking_starts = standing and a fallen or clip start).
inline double swing_pull_weight(double alpha, bool alpha_weighted, bool walking) {
  if (!walking) return 0.0;
  if (!alpha_weighted) return 1.0;
  return std::isfinite(alpha) ? std::clamp(alpha, 0.0, 1.0) : 0.0;
}

}  // namespace trainer
