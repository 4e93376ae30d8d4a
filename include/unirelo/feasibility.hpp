// unirelo/feasibility.hpp — support-feasibility assessment of Sec. III-C: load-bearing contacts and
// contact redundancy n^c, the transition weight ζ, the knee error, foot slip and downhill drift
// (Eq. 7), and the support-feasibility reward R^feas (Eq. 8), both from StepSignals and as a scalar
// function of the plain quantities. Eigen only (no CGAL).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>

#include "unirelo/core.hpp"
#include "unirelo/detail/tangent_frame.hpp"
#include "unirelo/state.hpp"

namespace unirelo {

/// Weights and thresholds of Sec. III-C. The paper gives none of these numbers; every default is a
/// project choice recorded in docs/parameters.md (rows from notes/params-h2.md).
template <typename Scalar>
struct FeasibilityParams {
  /// f_n^min [N]: a site bears load when its normal force exceeds this. ≈6 % of the G1's weight
  /// (33.3 kg · 9.81 ≈ 327 N), well above contact-solver chatter.
  Scalar f_n_min = Scalar(20);
  Scalar k_h = Scalar(20);    ///< ζ slope in height [1/m].
  Scalar h_s = Scalar(0.5);   ///< ζ height switch point h_s [m] (G1 pelvis ≈ 0.75 m standing, ≈ 0.3 m sitting).
  Scalar k_o = Scalar(8);     ///< ζ slope in uprightness [-].
  Scalar o_s = Scalar(0.7);   ///< ζ uprightness switch point o_s (≈ 45° tilt).
  /// Admissible knee interval [lo, hi] [rad] per terrain, indexed by Terrain's integer value. Deeper
  /// flexion on steeper slopes (Sec. IV: the robot "increases knee flexion" on inclines); flat is
  /// centred on the G1 walking default 0.3 rad. G1 knee range is [−0.087, 2.88].
  std::array<std::array<Scalar, 2>, kNumTerrains> knee_interval{{
      {Scalar(0.10), Scalar(0.60)},   // flat
      {Scalar(0.15), Scalar(0.70)},   // gravel
      {Scalar(0.25), Scalar(0.85)},   // slope 10°
      {Scalar(0.35), Scalar(1.00)},   // slope 15°
  }};
  Scalar w_c = Scalar(0.5);   ///< weight of (1 − ζ) log(1 + n^c).
  Scalar w_m = Scalar(5.0);   ///< weight of the support margin [1/m].
  Scalar w_k = Scalar(1.0);   ///< weight of the knee error [1/rad²].
  Scalar w_s = Scalar(1.0);   ///< weight of foot slip [s²/m²].
  Scalar w_d = Scalar(1.0);   ///< weight of downhill drift [s/m].
  Scalar epsilon = Scalar(1e-6);  ///< ε of the slip denominator Σ c_b + ε.

  /// Same as the free function validate(*this) (member form, as EnergyParams/TaskParams have).
  void validate() const;
};

/// Throws std::invalid_argument unless every weight is finite and ≥ 0, ε > 0, k_h, k_o ≥ 0 and every
/// knee interval has lo ≤ hi.
template <typename Scalar>
void validate(const FeasibilityParams<Scalar>& p) {
  const auto ok = [](Scalar v) { return std::isfinite(v) && v >= Scalar(0); };
  UNIRELO_THROW_UNLESS(std::isfinite(p.f_n_min), "f_n_min =", p.f_n_min);
  UNIRELO_THROW_UNLESS(ok(p.k_h) && ok(p.k_o) && std::isfinite(p.h_s) && std::isfinite(p.o_s), "k_h =", p.k_h,
                       "h_s =", p.h_s, "k_o =", p.k_o, "o_s =", p.o_s);
  UNIRELO_THROW_UNLESS(ok(p.w_c) && ok(p.w_m) && ok(p.w_k) && ok(p.w_s) && ok(p.w_d), "w_c =", p.w_c, "w_m =", p.w_m,
                       "w_k =", p.w_k, "w_s =", p.w_s, "w_d =", p.w_d);
  UNIRELO_THROW_UNLESS(std::isfinite(p.epsilon) && p.epsilon > Scalar(0), "epsilon =", p.epsilon);
  for (int i = 0; i < kNumTerrains; ++i) {
    const auto& iv = p.knee_interval[static_cast<std::size_t>(i)];
    UNIRELO_THROW_UNLESS(std::isfinite(iv[0]) && std::isfinite(iv[1]) && iv[0] <= iv[1], "terrain", i,
                         "knee interval =", iv[0], iv[1]);
  }
}

template <typename Scalar>
void FeasibilityParams<Scalar>::validate() const {
  unirelo::validate(*this);
}

/// Per-step feasibility terms (all in the units of Eq. 7-8).
template <typename Scalar>
struct FeasibilityResult {
  int n_c = 0;                 ///< contact redundancy n^c = Σ_j c_j.
  Scalar zeta = Scalar(0);     ///< ζ_t ∈ [0, 1].
  Scalar knee_err = Scalar(0); ///< e^knee [rad²].
  Scalar slip = Scalar(0);     ///< e_slip [m²/s²].
  Scalar down = Scalar(0);     ///< e^down [m/s] (before χ_ξ).
  Scalar feas = Scalar(0);     ///< R^feas of Eq. (8).
};

/// c_j = 𝕀[f_Wᵀ n_W > f_min] (Sec. III-C). NaN forces are not load bearing.
template <typename Scalar>
[[nodiscard]] inline bool load_bearing(const Vec3<Scalar>& f_W, const Vec3<Scalar>& n_W, Scalar f_min) noexcept {
  return f_W.dot(n_W) > f_min;
}

/// n^c = Σ_{j < num_sites} c_j over every support site (feet and non-foot sites). `n_W` should be the
/// sanitized unit normal (TangentFrame::n). num_sites is clamped to [0, kMaxSupportSites].
template <typename Scalar>
[[nodiscard]] int contact_redundancy(const StepSignals<Scalar>& s, const Vec3<Scalar>& n_W, Scalar f_min) noexcept {
  const int m = std::min(std::max(s.num_sites, 0), kMaxSupportSites);
  int count = 0;
  for (int j = 0; j < m; ++j) count += load_bearing(s.f_WS[static_cast<std::size_t>(j)], n_W, f_min) ? 1 : 0;
  return count;
}

/// Numerically stable logistic σ(x) = 1 / (1 + e^(−x)); exact 0/1 limits for ±∞, never overflows.
/// NaN propagates.
template <typename Scalar>
[[nodiscard]] inline Scalar stable_sigmoid(Scalar x) noexcept {
  if (x >= Scalar(0)) return Scalar(1) / (Scalar(1) + std::exp(-x));
  const Scalar e = std::exp(x);  // x < 0 (or NaN): e ∈ [0, 1)
  return e / (Scalar(1) + e);
}

/// ζ = sigmoid(k_h (h − h_s) + k_o (o − o_s)) (Sec. III-C). Stable for arbitrarily large |argument|;
/// if the argument is NaN (e.g. h = +∞ with k_h = 0) the result is NaN.
template <typename Scalar>
[[nodiscard]] inline Scalar zeta(Scalar h, Scalar o, const FeasibilityParams<Scalar>& p) noexcept {
  return stable_sigmoid(p.k_h * (h - p.h_s) + p.k_o * (o - p.o_s));
}

/// e^knee = Σ_{b∈{L,R}} dist(knee_b, [lo_ξ, hi_ξ])² [rad²] (Sec. III-C). An out-of-range terrain
/// value uses the flat interval. NaN angles propagate.
template <typename Scalar>
[[nodiscard]] inline Scalar knee_error(const std::array<Scalar, 2>& knee, Terrain xi,
                                       const FeasibilityParams<Scalar>& p) noexcept {
  const auto idx = static_cast<std::size_t>(xi);
  const auto& iv = p.knee_interval[idx < static_cast<std::size_t>(kNumTerrains) ? idx : 0];
  Scalar e = Scalar(0);
  for (const Scalar q : knee) {
    const Scalar d = q < iv[0] ? iv[0] - q : (q > iv[1] ? q - iv[1] : (q == q ? Scalar(0) : q));
    e += d * d;
  }
  return e;
}

/// e_slip of Eq. (7): Σ_b c_b ‖P∥ v_b‖² / (Σ_b c_b + ε) over the two feet b ∈ {L, R}, where c_b is the
/// load criterion of support site b (site 0 = left, 1 = right; a foot whose site index ≥ num_sites is
/// unloaded). [m²/s²]. 0 when no foot bears load.
template <typename Scalar>
[[nodiscard]] Scalar slip_error(const StepSignals<Scalar>& s, const TangentFrame<Scalar>& frame,
                                const FeasibilityParams<Scalar>& p) noexcept {
  Scalar num = Scalar(0), den = Scalar(0);
  for (int b = 0; b < 2; ++b) {
    if (b >= s.num_sites) break;
    if (!load_bearing(s.f_WS[static_cast<std::size_t>(b)], frame.n, p.f_n_min)) continue;
    num += frame.tangent(s.v_WF[static_cast<std::size_t>(b)]).squaredNorm();
    den += Scalar(1);
  }
  return num / (den + p.epsilon);
}

/// e^down of Eq. (7): [dᵀ P∥ v_WR]_+ with d the normalized tangent projection of gravity. [m/s]
/// When the projection vanishes, ‖P∥ g‖² ≤ Constants::degenerate_sq() · ‖g‖² (flat ground, or g = 0),
/// there is no downhill direction and e^down = 0.
template <typename Scalar>
[[nodiscard]] Scalar downhill_drift(const TangentFrame<Scalar>& frame, const Vec3<Scalar>& g_W,
                                    const Vec3<Scalar>& v_WR) noexcept {
  const Vec3<Scalar> g_t = frame.tangent(g_W);
  const Scalar g_t_sq = g_t.squaredNorm();
  if (!(g_t_sq > Constants<Scalar>::degenerate_sq() * g_W.squaredNorm())) return Scalar(0);
  // dᵀ P∥ v = dᵀ v because d lies in the plane; P∥ is kept for symmetry with Eq. (7).
  const Scalar drift = g_t.dot(frame.tangent(v_WR)) / std::sqrt(g_t_sq);
  return drift > Scalar(0) ? drift : Scalar(0);
}

/// The plain per-step quantities R^feas (Eq. 8) is made of, named so that a simulator without
/// StepSignals can fill them from its own computation (a struct rather than six positional scalars,
/// which are easy to swap unnoticed: several share units). Zero-initialized.
template <typename Scalar>
struct FeasibilityRewardInputs {
  Scalar zeta = Scalar(0);      ///< ζ_t ∈ [0, 1] (see zeta()).
  int n_c = 0;                  ///< contact redundancy n^c ≥ 0 (see contact_redundancy()).
  Scalar margin = Scalar(0);    ///< signed support margin m^sup [m] (support_margin(...).margin).
  Scalar knee_err = Scalar(0);  ///< e^knee [rad²] (see knee_error()).
  Scalar slip = Scalar(0);      ///< e_slip [m²/s²] (see slip_error()).
  Scalar down = Scalar(0);      ///< e^down [m/s] before χ_ξ (see downhill_drift()).
};

/// R^feas of Eq. (8) from the plain quantities:
///   R^feas = (1 − ζ) w_c log(1 + n^c) + ζ (w_m m^sup − w_k e^knee − w_s e_slip − χ_ξ w_d e^down),
/// with χ_ξ = is_inclined(ξ) (so e^down does not enter on flat ground and gravel, even when NaN).
/// Units: w_m m^sup, w_k e^knee, w_s e_slip and w_d e^down are dimensionless with the weights' units
/// of FeasibilityParams. A negative n^c is read as 0 (no load-bearing contact); NaN in the other
/// inputs propagates (a broken signal must not look like a feasible state). The feasibility() overloads
/// below compute their `feas` with this function. Never throws, never allocates.
template <typename Scalar>
[[nodiscard]] inline Scalar feasibility_reward(const FeasibilityRewardInputs<Scalar>& in, Terrain xi,
                                               const FeasibilityParams<Scalar>& p) noexcept {
  const Scalar n_c = static_cast<Scalar>(in.n_c > 0 ? in.n_c : 0);
  const Scalar down = is_inclined(xi) ? p.w_d * in.down : Scalar(0);
  return (Scalar(1) - in.zeta) * p.w_c * std::log1p(n_c) +
         in.zeta * (p.w_m * in.margin - p.w_k * in.knee_err - p.w_s * in.slip - down);
}

/// Every term of Sec. III-C for one env and R^feas of Eq. (8) (see feasibility_reward), from the
/// step signals. `frame` must be make_tangent_frame(s.n_W) (the pipeline computes it once);
/// `margin` is support_margin(...).margin. All terms are filled into the result.
template <typename Scalar>
[[nodiscard]] FeasibilityResult<Scalar> feasibility(const StepSignals<Scalar>& s, const TangentFrame<Scalar>& frame,
                                                    Scalar margin, const FeasibilityParams<Scalar>& p) noexcept {
  FeasibilityResult<Scalar> r;
  r.n_c = contact_redundancy(s, frame.n, p.f_n_min);
  r.zeta = zeta(s.h, s.o, p);
  r.knee_err = knee_error(s.knee, s.terrain, p);
  r.slip = slip_error(s, frame, p);
  r.down = downhill_drift(frame, s.g_W, s.v_WR);
  FeasibilityRewardInputs<Scalar> in;
  in.zeta = r.zeta;
  in.n_c = r.n_c;
  in.margin = margin;
  in.knee_err = r.knee_err;
  in.slip = r.slip;
  in.down = r.down;
  r.feas = feasibility_reward(in, s.terrain, p);
  return r;
}

/// Same as above, building the tangent frame from s.n_W (with make_tangent_frame's fallbacks).
template <typename Scalar>
[[nodiscard]] FeasibilityResult<Scalar> feasibility(const StepSignals<Scalar>& s, Scalar margin,
                                                    const FeasibilityParams<Scalar>& p) noexcept {
  return feasibility(s, make_tangent_frame<Scalar>(s.n_W), margin, p);
}

}  // namespace unirelo
