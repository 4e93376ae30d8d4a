// unirelo/task.hpp — the task reward of Eq. (11): rising (height + uprightness) blended with
// command tracking in the terrain-relative heading frame, weights from Table I rows 1-4.
// Eigen/Core only.
#pragma once

#include <cmath>

#include "unirelo/core.hpp"

namespace unirelo {

/// How Eq. (11) hands the task reward over from rising to command tracking.
enum class TaskBlend {
  /// R_task = (1 − α) R_rise + α R_cmd, Eq. (11) as written.
  kPaper,
  /// R_task = R_rise + α R_cmd: the rise reward stays on once recovered and tracking is blended in.
  /// With Table I's weights R_rise reaches 5.5 when standing but R_cmd at most 1.65, so under
  /// kPaper becoming viable (α → 1) *lowers* the task reward of a tall robot by up to 3.85 per step
  /// and a learner is pushed to stay just short of viability; kRetainRise is non-decreasing in α
  /// for any R_rise, R_cmd ≥ 0 (docs/equations.md).
  kRetainRise,
};

/// How the two rise terms of Eq. (11) combine into R_rise.
enum class RiseForm {
  /// R_rise = w_h r_h + w_o r_o, Eq. (11) as written.
  kSum,
  /// R_rise = (w_h + w_o) r_h r_o (a get-up training aid; HoST and "Learning to Get Up" multiply
  /// their task terms the same way). Under kSum a robot that lifts its pelvis while upside down
  /// (o < 0: hips up, head and hands on the floor) keeps most of the height reward, and learners
  /// settle there; the product pays height only as far as the body is upright. Same range
  /// [0, w_h + w_o], same value standing upright, never above kSum (docs/parameters.md).
  kProduct,
};

/// Weights (Table I) and the shaping choices the paper leaves open (docs/parameters.md).
template <typename Scalar>
struct TaskParams {
  Scalar w_height = Scalar(4.5);   ///< Table I "Terrain-relative height".
  Scalar w_upright = Scalar(1.0);  ///< Table I "Body uprightness".
  Scalar w_lin = Scalar(0.65);     ///< Table I "Linear-velocity tracking".
  Scalar w_yaw = Scalar(1.0);      ///< Table I "Yaw-rate tracking".
  Scalar h_target = Scalar(0.78);  ///< standing terrain-relative pelvis height [m] (r_h saturates here).
  Scalar sigma_lin = Scalar(0.25); ///< σ_v of exp(-|e_v|²/σ_v) [m²/s²].
  Scalar sigma_yaw = Scalar(0.25); ///< σ_ω of exp(-e_ω²/σ_ω) [rad²/s²].
  TaskBlend blend = TaskBlend::kPaper;  ///< Eq. (11) hand-over (see TaskBlend).
  RiseForm rise_form = RiseForm::kSum;  ///< how r_h and r_o combine (see RiseForm).

  /// @throws std::invalid_argument unless h_target, sigma_lin, sigma_yaw > 0 and weights ≥ 0.
  void validate() const {
    UNIRELO_THROW_UNLESS(h_target > Scalar(0), "h_target =", h_target);
    UNIRELO_THROW_UNLESS(sigma_lin > Scalar(0) && sigma_yaw > Scalar(0), "sigma_lin =", sigma_lin,
                         "sigma_yaw =", sigma_yaw);
    UNIRELO_THROW_UNLESS(w_height >= Scalar(0) && w_upright >= Scalar(0) && w_lin >= Scalar(0) &&
                             w_yaw >= Scalar(0),
                         "weights =", w_height, w_upright, w_lin, w_yaw);
  }
};

/// Unweighted and weighted pieces of R_rise (for logging).
template <typename Scalar>
struct RiseTerms {
  Scalar r_height = Scalar(0);   ///< r_h ∈ [0, 1].
  Scalar r_upright = Scalar(0);  ///< r_o ∈ [0, 1].
  Scalar total = Scalar(0);      ///< w_h r_h + w_o r_o (kSum) or (w_h + w_o) r_h r_o (kProduct).
};

/// Height term r_h(h) = clip(h / h_target, 0, 1): a linear ramp from lying (h ≈ 0.1 m) to standing,
/// so every centimetre of rising is rewarded and standing taller than h_target is not. NaN → 0.
template <typename Scalar>
[[nodiscard]] inline Scalar rise_height_term(Scalar h, const TaskParams<Scalar>& p) noexcept {
  const Scalar r = h / p.h_target;
  if (!(r > Scalar(0))) return Scalar(0);
  return r < Scalar(1) ? r : Scalar(1);
}

/// Uprightness term r_o(o) = clip((1 + o)/2, 0, 1), with o = n_Wᵀ z_B ∈ [-1, 1]: 0 upside down,
/// 1/2 lying on the side or belly/back, 1 upright along the terrain normal. NaN → 0.
template <typename Scalar>
[[nodiscard]] inline Scalar rise_upright_term(Scalar o) noexcept {
  const Scalar r = Scalar(0.5) * (Scalar(1) + o);
  if (!(r > Scalar(0))) return Scalar(0);
  return r < Scalar(1) ? r : Scalar(1);
}

template <typename Scalar>
[[nodiscard]] inline RiseTerms<Scalar> rise_terms(Scalar h, Scalar o, const TaskParams<Scalar>& p) noexcept {
  RiseTerms<Scalar> t;
  t.r_height = rise_height_term(h, p);
  t.r_upright = rise_upright_term(o);
  t.total = p.rise_form == RiseForm::kProduct ? (p.w_height + p.w_upright) * t.r_height * t.r_upright
                                              : p.w_height * t.r_height + p.w_upright * t.r_upright;
  return t;
}

/// R_rise = w_h r_h(h) + w_o r_o(o) ∈ [0, w_h + w_o] (Eq. 11, Table I rows 1-2), or the product
/// form (w_h + w_o) r_h r_o when p.rise_form is RiseForm::kProduct.
template <typename Scalar>
[[nodiscard]] inline Scalar rise_reward(Scalar h, Scalar o, const TaskParams<Scalar>& p) noexcept {
  return rise_terms(h, o, p).total;
}

/// Terrain-relative heading frame H (docs/conventions.md): z_H = n_W, x_H = normalized tangent-plane
/// projection of the base x axis, y_H = z_H × x_H (right-handed, orthonormal).
template <typename Scalar>
struct HeadingFrame {
  Vec3<Scalar> x_H = Vec3<Scalar>::UnitX();
  Vec3<Scalar> y_H = Vec3<Scalar>::UnitY();
  Vec3<Scalar> z_H = Vec3<Scalar>::UnitZ();
  /// Which x_H source was used: 0 = base x axis, 1 = world x, 2 = world y (see heading_frame()).
  /// +4 if n_W was degenerate and world z was used as the normal.
  int fallback = 0;
};

/// Builds H from the terrain normal and the base orientation. n_W is normalized; if it is not finite
/// or its squared norm is below Constants::degenerate_sq(), world z is used (fallback += 4).
/// x_H = P∥ x_B / |P∥ x_B| with P∥ = I - n nᵀ and x_B = R_WB.col(0); if that projection is degenerate
/// (base x along the normal, e.g. the robot lying with its head up a wall-like normal, or a non-finite
/// R_WB) the projection of world x is used, and if that is degenerate too (n ∥ world x) world y.
/// Never throws; the result is always orthonormal and right-handed.
template <typename Scalar>
[[nodiscard]] inline HeadingFrame<Scalar> heading_frame(const Vec3<Scalar>& n_W, const Mat3<Scalar>& R_WB) noexcept {
  HeadingFrame<Scalar> f;
  const Scalar tiny = Constants<Scalar>::degenerate_sq();
  const Scalar nn = n_W.squaredNorm();
  if (std::isfinite(nn) && nn >= tiny) {
    f.z_H = n_W / std::sqrt(nn);
  } else {
    f.z_H = Vec3<Scalar>::UnitZ();
    f.fallback = 4;
  }
  const Vec3<Scalar>& z = f.z_H;
  const Vec3<Scalar> candidates[3] = {R_WB.col(0), Vec3<Scalar>::UnitX(), Vec3<Scalar>::UnitY()};
  for (int c = 0; c < 3; ++c) {
    const Vec3<Scalar> t = candidates[c] - z * z.dot(candidates[c]);
    const Scalar tt = t.squaredNorm();
    if (std::isfinite(tt) && tt >= tiny) {
      f.x_H = t / std::sqrt(tt);
      f.fallback += c;
      break;
    }
  }
  // World x and y cannot both be (nearly) parallel to a unit z, so the loop always succeeds.
  // y_H = z_H × x_H, written out so this header needs Eigen/Core only (cross() lives in Geometry).
  const Vec3<Scalar>& x = f.x_H;
  f.y_H = Vec3<Scalar>(z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]);
  return f;
}

/// Tracked velocities [v_x, v_y, ω_z] in H: v_x = x_Hᵀ v_WR, v_y = y_Hᵀ v_WR, ω_z = z_Hᵀ w_WR.
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> heading_velocities(const HeadingFrame<Scalar>& f, const Vec3<Scalar>& v_WR,
                                                     const Vec3<Scalar>& w_WR) noexcept {
  return Vec3<Scalar>(f.x_H.dot(v_WR), f.y_H.dot(v_WR), f.z_H.dot(w_WR));
}

/// Pieces of R_cmd (for logging and for the CTE metric).
template <typename Scalar>
struct CommandTerms {
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();  ///< [v_x, v_y, ω_z] in H.
  Scalar r_lin = Scalar(0);  ///< exp(-|v_xy - u_xy|²/σ_v) ∈ [0, 1].
  Scalar r_yaw = Scalar(0);  ///< exp(-(ω_z - u_ω)²/σ_ω) ∈ [0, 1].
  Scalar total = Scalar(0);  ///< w_v r_lin + w_ω r_yaw.
};

namespace detail {
/// exp(-err²/σ) with a non-finite error giving 0 (no tracking reward) instead of NaN.
template <typename Scalar>
[[nodiscard]] inline Scalar tracking_kernel(Scalar err_sq, Scalar sigma) noexcept {
  const Scalar r = std::exp(-err_sq / sigma);
  return r == r ? r : Scalar(0);
}
}  // namespace detail

/// Command-tracking terms in H for the command u = [v_x^cmd, v_y^cmd, ω_z^cmd].
template <typename Scalar>
[[nodiscard]] inline CommandTerms<Scalar> command_terms(const Vec3<Scalar>& v_WR, const Vec3<Scalar>& w_WR,
                                                        const Vec3<Scalar>& n_W, const Mat3<Scalar>& R_WB,
                                                        const Vec3<Scalar>& cmd,
                                                        const TaskParams<Scalar>& p) noexcept {
  CommandTerms<Scalar> t;
  t.velocity = heading_velocities(heading_frame(n_W, R_WB), v_WR, w_WR);
  const Scalar ex = t.velocity[0] - cmd[0];
  const Scalar ey = t.velocity[1] - cmd[1];
  const Scalar ew = t.velocity[2] - cmd[2];
  t.r_lin = detail::tracking_kernel(ex * ex + ey * ey, p.sigma_lin);
  t.r_yaw = detail::tracking_kernel(ew * ew, p.sigma_yaw);
  t.total = p.w_lin * t.r_lin + p.w_yaw * t.r_yaw;
  return t;
}

/// R_cmd = w_v exp(-|v_xy - u_xy|²/σ_v) + w_ω exp(-(ω_z - u_ω)²/σ_ω) ∈ [0, w_v + w_ω]
/// (Eq. 11, Table I rows 3-4), velocities in the heading frame H.
template <typename Scalar>
[[nodiscard]] inline Scalar command_reward(const Vec3<Scalar>& v_WR, const Vec3<Scalar>& w_WR,
                                           const Vec3<Scalar>& n_W, const Mat3<Scalar>& R_WB,
                                           const Vec3<Scalar>& cmd, const TaskParams<Scalar>& p) noexcept {
  return command_terms(v_WR, w_WR, n_W, R_WB, cmd, p).total;
}

/// Task reward, Eq. (11): R_task = (1 - α) R_rise + α R_cmd, α clipped to [0, 1], NaN α → 0
/// (pure rising, as gates()).
template <typename Scalar>
[[nodiscard]] inline Scalar task_reward(Scalar alpha, Scalar rise, Scalar cmd) noexcept {
  Scalar a = alpha;
  if (!(a > Scalar(0))) a = Scalar(0);
  if (a > Scalar(1)) a = Scalar(1);
  return (Scalar(1) - a) * rise + a * cmd;
}

/// Task reward with a chosen hand-over: kPaper is Eq. (11) (the overload above), kRetainRise is
/// R_rise + α R_cmd. α clipped to [0, 1], NaN α → 0 in both.
template <typename Scalar>
[[nodiscard]] inline Scalar task_reward(Scalar alpha, Scalar rise, Scalar cmd, TaskBlend blend) noexcept {
  if (blend == TaskBlend::kPaper) return task_reward(alpha, rise, cmd);
  Scalar a = alpha;
  if (!(a > Scalar(0))) a = Scalar(0);
  if (a > Scalar(1)) a = Scalar(1);
  return rise + a * cmd;
}

}  // namespace unirelo
