// unirelo/gates.hpp — progress-dependent gates of the three AMP branches: continuous gates (Eq. 2),
// their derivative, the one-hot "hard-gated routing" ablation (Eq. 14) and the single-scale ablation.
// Eigen/Core only.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "unirelo/core.hpp"

namespace unirelo {

/// Branch indices of the motion-prior bank 𝓘 = {frame, seq, gait} (Sec. III-B).
inline constexpr int kBranchFrame = 0;  ///< Φ_frame, one frame.
inline constexpr int kBranchSeq = 1;    ///< Φ_seq, five-frame window.
inline constexpr int kBranchGait = 2;   ///< Φ_gait, ten-frame window.
inline constexpr int kNumBranches = 3;

/// Temporal horizon H_i of branch i (Eq. 3): frame 1, seq 5, gait 10 frames.
inline constexpr std::array<int, 3> kBranchHorizon{1, 5, 10};

/// Horizon we suggest for the single discriminator of the "Single-scale AMP" ablation (GateMode::kSingle),
/// which the paper trains on "the complete recovery-to-locomotion sequence": the longest horizon
/// of the bank, so it sees the same temporal context as the gait branch. It lives in slot 0.
inline constexpr int kSingleBranchHorizon = 10;

/// How the gates enter reward fusion (Eq. 4) and policy-sample weighting (Eq. 5).
enum class GateMode : std::uint8_t {
  kContinuous = 0,  ///< UniReLo: g(α) of Eq. (2).
  kHard = 1,        ///< "Hard-gated Routing" ablation: one-hot argmax of g(α), Eq. (14).
  kSingle = 2,      ///< "Single-scale AMP" ablation: one discriminator, all weight on slot 0.
};

namespace detail {

/// α ↦ clip(α, 0, 1) with NaN ↦ 0 (see gates()).
template <typename Scalar>
[[nodiscard]] inline Scalar clip_progress(Scalar alpha) noexcept {
  if (!(alpha > Scalar(0))) return Scalar(0);  // also catches NaN
  if (alpha > Scalar(1)) return Scalar(1);
  return alpha;
}

}  // namespace detail

/// Continuous gate vector of Eq. (2):
///   g(α) = [(1-α)², 4α(1-α), α²]ᵀ / Z,   Z = 1 + 2α(1-α),
/// ordered [frame, seq, gait]. The entries are non-negative and sum to one (Z is exactly the sum of
/// the three numerators). α is first clipped to [0, 1] (±inf saturate). A NaN α is treated as α = 0,
/// i.e. all weight on the frame branch: NaN progress can only come from a broken recovery energy,
/// and "not recovered" is the conservative reading; it is also what progress() returns for a NaN
/// energy, so the two stay consistent. Never throws, never allocates.
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> gates(Scalar alpha) noexcept {
  const Scalar a = detail::clip_progress(alpha);
  const Scalar b = Scalar(1) - a;
  const Scalar n0 = b * b;
  const Scalar n1 = Scalar(4) * a * b;
  const Scalar n2 = a * a;
  const Scalar z = n0 + n1 + n2;  // = 1 + 2α(1-α) ∈ [1, 1.5]
  return Vec3<Scalar>(n0 / z, n1 / z, n2 / z);
}

/// Analytic derivative dg/dα of Eq. (2) with n_i the numerators and Z = 1 + 2α - 2α²:
///   dg_i/dα = (n_i' Z - n_i Z') / Z²,  n' = [-2(1-α), 4-8α, 2α],  Z' = 2 - 4α.
/// Returned for α in the open interval (0, 1). Outside it (α ≤ 0, α ≥ 1, NaN) the clipped gates are
/// constant, so the derivative is 0; at the end points themselves we return the outer one-sided
/// derivative (0). The entries always sum to zero.
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> gates_derivative(Scalar alpha) noexcept {
  if (!(alpha > Scalar(0) && alpha < Scalar(1))) return Vec3<Scalar>::Zero();
  const Scalar a = alpha;
  const Scalar b = Scalar(1) - a;
  const Scalar z = Scalar(1) + Scalar(2) * a * b;
  const Scalar dz = Scalar(2) - Scalar(4) * a;
  const Scalar inv_z2 = Scalar(1) / (z * z);
  return Vec3<Scalar>((Scalar(-2) * b * z - b * b * dz) * inv_z2,
                      ((Scalar(4) - Scalar(8) * a) * z - Scalar(4) * a * b * dz) * inv_z2,
                      (Scalar(2) * a * z - a * a * dz) * inv_z2);
}

/// argmax_i g_i(α) over the gates as computed by gates(); on a tie the LOWER index wins.
/// Analytically g_frame = g_seq at α = 1/5 (both 16/33, g_gait = 1/33) and g_seq = g_gait at
/// α = 4/5 (both 16/33); g_frame = g_gait only at α = 1/2 where g_seq = 2/3 dominates. Hence
///   α ∈ [0, 1/5] → 0 (frame),  (1/5, 4/5] → 1 (seq),  (4/5, 1] → 2 (gait),
/// up to rounding of the computed gates within a few ulps of 1/5 and 4/5. NaN α → 0 (as gates()).
template <typename Scalar>
[[nodiscard]] inline int dominant_branch(Scalar alpha) noexcept {
  const Vec3<Scalar> g = gates(alpha);
  int best = 0;
  if (g[1] > g[best]) best = 1;
  if (g[2] > g[best]) best = 2;
  return best;
}

/// One-hot gates of the hard-gated-routing ablation, Eq. (14): g̃_i = 𝕀[i = dominant_branch(α)].
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> hard_gates(Scalar alpha) noexcept {
  Vec3<Scalar> g = Vec3<Scalar>::Zero();
  g[dominant_branch(alpha)] = Scalar(1);
  return g;
}

/// The gate weights used by reward fusion (Eq. 4) and discriminator policy weighting (Eq. 5):
///   kContinuous → gates(α);  kHard → hard_gates(α);  kSingle → [1, 0, 0] for every α (the single
///   discriminator of the "Single-scale AMP" ablation occupies slot 0; slots 1 and 2 are unused and
///   get weight 0, so its reward is the plain AMP reward and its policy samples are unweighted).
/// An out-of-range mode value returns the continuous gates.
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> gate_weights(Scalar alpha, GateMode mode) noexcept {
  switch (mode) {
    case GateMode::kHard: return hard_gates(alpha);
    case GateMode::kSingle: return Vec3<Scalar>::UnitX();
    case GateMode::kContinuous: break;
  }
  return gates(alpha);
}

/// Horizon of slot i under a gate mode: kBranchHorizon[i], except kSingle whose slot 0 uses
/// kSingleBranchHorizon (slots 1, 2 report 0 = unused). i outside [0, 3) → 0.
[[nodiscard]] constexpr int branch_horizon(GateMode mode, int i) noexcept {
  if (i < 0 || i >= kNumBranches) return 0;
  if (mode == GateMode::kSingle) return i == 0 ? kSingleBranchHorizon : 0;
  return kBranchHorizon[static_cast<std::size_t>(i)];
}

[[nodiscard]] inline const char* gate_mode_name(GateMode mode) noexcept {
  switch (mode) {
    case GateMode::kContinuous: return "continuous";
    case GateMode::kHard: return "hard";
    case GateMode::kSingle: return "single";
  }
  return "unknown";
}

}  // namespace unirelo
