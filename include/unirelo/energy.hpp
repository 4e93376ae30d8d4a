// unirelo/energy.hpp — recovery viability: the error vector e_ξ and energy E_ξ = βᵀe (Eq. 9),
// the recovery progress α (Eq. 10), the TCG reward R_feas + λ(E_t - γE_{t+1}) (Eq. 10) and an
// online per-env tracker for its potential term. Eigen/Core only.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "unirelo/core.hpp"

namespace unirelo {

/// Index of each entry of the error vector e_ξ (Sec. III-C, "Recovery Viability and Progress").
enum RecoveryError : int {
  kErrMargin = 0,  ///< [m* - m_sup]_+            [m]
  kErrKnee = 1,    ///< e_knee                   [rad²]
  kErrSlip = 2,    ///< e_slip                   [m²/s²]
  kErrHeight = 3,  ///< [h* - h]_+                [m]
  kErrUpright = 4, ///< [o* - o]_+                [-]
  kErrDown = 5,    ///< χ_ξ e_down               [m/s]
};

/// Thresholds and weights of Eqs. (9)-(10). The paper gives no values; these defaults are ours for
/// the G1 (docs/parameters.md gives the reasons). Units: SI.
template <typename Scalar>
struct EnergyParams {
  /// β of Eq. (9), ordered as RecoveryError: margin, knee, slip, height, upright, downhill.
  Eigen::Matrix<Scalar, 6, 1> beta = (Eigen::Matrix<Scalar, 6, 1>() << Scalar(10), Scalar(2), Scalar(1),
                                      Scalar(5), Scalar(2), Scalar(2)).finished();
  Scalar m_star = Scalar(0.01);  ///< m*: required signed support margin [m].
  Scalar h_star = Scalar(0.70);  ///< h*: required terrain-relative base height [m].
  Scalar o_star = Scalar(0.90);  ///< o*: required uprightness n_Wᵀ z_B (≈ 25.8° tilt).
  Scalar e_tol = Scalar(0.10);   ///< E_tol: viable iff E ≤ E_tol.
  Scalar e_norm = Scalar(4.0);   ///< E_norm: energy at (and above) which α = 0.
  Scalar eps = Constants<Scalar>::epsilon();  ///< ε of Eq. (10).

  /// @throws std::invalid_argument unless β ≥ 0 (finite), E_norm > E_tol ≥ 0 and ε ≥ 0.
  void validate() const {
    UNIRELO_THROW_UNLESS(beta.allFinite() && (beta.array() >= Scalar(0)).all(), "beta =", beta.transpose());
    UNIRELO_THROW_UNLESS(std::isfinite(e_tol) && e_tol >= Scalar(0), "e_tol =", e_tol);
    UNIRELO_THROW_UNLESS(std::isfinite(e_norm) && e_norm > e_tol, "e_norm =", e_norm, "e_tol =", e_tol);
    UNIRELO_THROW_UNLESS(eps >= Scalar(0), "eps =", eps);
  }
};

namespace detail {
/// [x]_+ that lets NaN through (std::max(0, NaN) would silently give 0 and make a NaN state look viable).
template <typename Scalar>
[[nodiscard]] inline Scalar pos_part(Scalar x) noexcept {
  return x < Scalar(0) ? Scalar(0) : x;
}
}  // namespace detail

/// The plain quantities the error vector e_ξ is made of, by name (six positional scalars of mixed
/// units were too easy to swap). Zero-initialized; fill each field.
template <typename Scalar>
struct RecoveryErrorInputs {
  Scalar margin = Scalar(0);    ///< signed support margin m^sup [m] (Eq. 6).
  Scalar knee_err = Scalar(0);  ///< e^knee [rad²] (Sec. III-C).
  Scalar slip = Scalar(0);      ///< e_slip [m²/s²] (Eq. 7).
  Scalar h = Scalar(0);         ///< terrain-relative base height h_ξ [m].
  Scalar o = Scalar(0);         ///< uprightness o = n_Wᵀ z_B [-].
  Scalar down = Scalar(0);      ///< e^down [m/s] before χ_ξ (Eq. 7).
};

/// The six-entry non-negative error vector e_ξ of Sec. III-C (inputs of Eq. 9):
///   e = [ [m*-m]_+, e_knee, e_slip, [h*-h]_+, [o*-o]_+, χ_ξ e_down ]ᵀ.
/// `knee_err`, `slip`, `down` are the (non-negative) quantities of Eqs. (7)-(8) computed elsewhere;
/// negative values are clamped to 0. On flat ground and gravel the last entry is exactly 0 whatever
/// `down` is (χ_ξ = 0, even for NaN). A NaN input propagates to its entry (so E is NaN, α = 0 and the
/// state is not viable) instead of being read as "no error".
template <typename Scalar>
[[nodiscard]] inline Eigen::Matrix<Scalar, 6, 1> recovery_errors(const RecoveryErrorInputs<Scalar>& in, Terrain xi,
                                                                 const EnergyParams<Scalar>& p) noexcept {
  Eigen::Matrix<Scalar, 6, 1> e;
  e[kErrMargin] = detail::pos_part(p.m_star - in.margin);
  e[kErrKnee] = detail::pos_part(in.knee_err);
  e[kErrSlip] = detail::pos_part(in.slip);
  e[kErrHeight] = detail::pos_part(p.h_star - in.h);
  e[kErrUpright] = detail::pos_part(p.o_star - in.o);
  e[kErrDown] = is_inclined(xi) ? detail::pos_part(in.down) : Scalar(0);
  return e;
}

/// Recovery energy, Eq. (9): E_ξ = βᵀ e_ξ ≥ 0 (lower = closer to stable locomotion).
template <typename Scalar>
[[nodiscard]] inline Scalar recovery_energy(const Eigen::Matrix<Scalar, 6, 1>& errors,
                                            const EnergyParams<Scalar>& p) noexcept {
  return p.beta.dot(errors);
}

/// Membership in the viable set 𝓡_ξ = {s : E_ξ(s) ≤ E_tol}. NaN E → false.
template <typename Scalar>
[[nodiscard]] inline bool is_viable(Scalar energy, const EnergyParams<Scalar>& p) noexcept {
  return energy <= p.e_tol;
}

/// Recovery progress, Eq. (10):
///   α = clip(1 - [E - E_tol]_+ / (E_norm - E_tol + ε), 0, 1).
/// α is non-increasing in E, equals 1 on the viable set and 0 for E ≥ E_norm + ε. So that
/// "α == 1 ⇔ is_viable(E)" holds exactly in floating point too, a non-viable E whose α would round
/// to 1 returns the largest Scalar below one instead. NaN E → α = 0 (treated as not recovered,
/// consistent with gates(NaN)); +inf → 0; -inf → 1.
template <typename Scalar>
[[nodiscard]] inline Scalar progress(Scalar energy, const EnergyParams<Scalar>& p) noexcept {
  if (energy <= p.e_tol) return Scalar(1);
  if (!(energy > p.e_tol)) return Scalar(0);  // NaN
  const Scalar a = Scalar(1) - (energy - p.e_tol) / (p.e_norm - p.e_tol + p.eps);
  constexpr Scalar kBelowOne = Scalar(1) - std::numeric_limits<Scalar>::epsilon() / Scalar(2);
  if (!(a > Scalar(0))) return Scalar(0);
  return a < kBelowOne ? a : kBelowOne;
}

/// Potential-based energy-reduction term of Eq. (10): λ_pot (E_t - γ E_{t+1}), i.e. shaping with the
/// potential Φ = -λ_pot E. Note λ(E_t - γE_{t+1}) = λ(E_t - E_{t+1}) + λ(1-γ)E_{t+1}: with γ < 1 a
/// high-energy state earns a small positive bias; that is inherent to potential-based shaping and
/// leaves the optimal policy unchanged.
template <typename Scalar>
[[nodiscard]] inline Scalar energy_potential(Scalar e_t, Scalar e_next, Scalar lambda_pot, Scalar gamma) noexcept {
  return lambda_pot * (e_t - gamma * e_next);
}

/// TCG reward of Eq. (10): R_TCG = R_feas + λ_pot (E_t - γ E_{t+1}).
template <typename Scalar>
[[nodiscard]] inline Scalar tcg_reward(Scalar feas, Scalar e_t, Scalar e_next, Scalar lambda_pot,
                                       Scalar gamma) noexcept {
  return feas + energy_potential(e_t, e_next, lambda_pot, gamma);
}

/// Weights of the TCG potential term (the paper gives no values; see docs/parameters.md).
template <typename Scalar>
struct TcgParams {
  Scalar lambda_pot = Scalar(2);   ///< λ_pot of Eq. (10).
  Scalar gamma = Scalar(0.99);     ///< γ of Eq. (10): the PPO discount.
};

/// Per-env store of the previous recovery energy, so the potential term λ(E_t - γE_{t+1}) can be
/// computed online: after each control step call step(env, E_new), which returns
/// λ(E_prev - γ E_new) and remembers E_new.
///
/// First-step rule: reset(env, E0) with a finite E0 (the energy of the episode's initial state)
/// makes the first step return λ(E0 - γE1), so an episode with γ = 1 telescopes to λ(E0 - E_T).
/// reset(env) — or a non-finite E0 — marks the previous energy unknown: the first step after it
/// returns 0 and only records E1. A non-finite E_new returns 0 and leaves the previous energy
/// unknown, so one bad step cannot produce two huge potential rewards. step() never returns inf or
/// NaN (an overflowing potential is 0, see step()).
template <typename Scalar>
class PotentialTracker {
 public:
  /// @throws std::invalid_argument unless num_envs ≥ 1. All envs start unknown.
  explicit PotentialTracker(int num_envs)
      : prev_(static_cast<std::size_t>(num_envs > 0 ? num_envs : 0),
              std::numeric_limits<Scalar>::quiet_NaN()) {
    UNIRELO_THROW_UNLESS(num_envs >= 1, "num_envs =", num_envs);
  }

  [[nodiscard]] int num_envs() const noexcept { return static_cast<int>(prev_.size()); }

  void reset(int env, Scalar e0) noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs());
    prev_[static_cast<std::size_t>(env)] = std::isfinite(e0) ? e0 : std::numeric_limits<Scalar>::quiet_NaN();
  }
  void reset(int env) noexcept { reset(env, std::numeric_limits<Scalar>::quiet_NaN()); }

  /// λ(E_prev - γ E_new), or 0 when E_prev is unknown or E_new is not finite; then stores E_new.
  /// The result is always finite: a potential that is not (finite energies whose λ(E_prev − γE_new)
  /// overflows, or a non-finite λ or γ) also returns 0, the same "no shaping this step" as for an
  /// unknown energy; E_new is still stored when it is finite.
  [[nodiscard]] Scalar step(int env, Scalar e_new, Scalar lambda_pot, Scalar gamma) noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs());
    Scalar& prev = prev_[static_cast<std::size_t>(env)];
    const bool known = std::isfinite(prev) && std::isfinite(e_new);
    const Scalar out = known ? energy_potential(prev, e_new, lambda_pot, gamma) : Scalar(0);
    prev = std::isfinite(e_new) ? e_new : std::numeric_limits<Scalar>::quiet_NaN();
    return std::isfinite(out) ? out : Scalar(0);
  }
  [[nodiscard]] Scalar step(int env, Scalar e_new, const TcgParams<Scalar>& p) noexcept {
    return step(env, e_new, p.lambda_pot, p.gamma);
  }

  /// The stored previous energy (NaN when unknown).
  [[nodiscard]] Scalar previous(int env) const noexcept { return prev_[static_cast<std::size_t>(env)]; }

 private:
  std::vector<Scalar> prev_;
};

}  // namespace unirelo
