// unirelo/terms.hpp — the regularization costs R_reg (Table I rows 5-9) and the total reward of
// Eq. (1). Eigen/Core only.
#pragma once

#include "unirelo/core.hpp"
#include "unirelo/state.hpp"

namespace unirelo {

/// Table I regularization weights.
template <typename Scalar>
struct RegParams {
  Scalar w_action_rate = Scalar(0.015);   ///< "Action variation".
  Scalar w_joint_vel = Scalar(2.5e-7);    ///< "Joint velocity".
  Scalar w_torque = Scalar(2.5e-6);       ///< "Joint torque".
  Scalar w_joint_limit = Scalar(100);     ///< "Joint-limit violation".
  Scalar w_collision = Scalar(1.0);       ///< "Undesired collision".
};

/// The weighted, non-negative regularization terms (R_reg = total is SUBTRACTED in Eq. 1).
template <typename Scalar>
struct RegTerms {
  Scalar action_rate = Scalar(0);  ///< w_a Σ_j (a_t,j - a_{t-1},j)²
  Scalar joint_vel = Scalar(0);    ///< w_q̇ Σ_j q̇_j²                          [rad²/s²]
  Scalar torque = Scalar(0);       ///< w_τ Σ_j τ_j²                           [N² m²]
  Scalar joint_limit = Scalar(0);  ///< w_lim Σ_j ([q_j - q_upper,j]_+ + [q_lower,j - q_j]_+)  [rad]
  Scalar collision = Scalar(0);    ///< w_col · (number of undesired contacts)
  Scalar total = Scalar(0);        ///< sum of the five.
};

/// Evaluates R_reg from the joint pointers of StepSignals (num_joints may be 0). A term whose input
/// array is nullptr is 0 (e.g. prev_action on the first step of an episode; the joint-limit term
/// needs q, q_lower and q_upper). Non-finite joint values propagate. No throw, no allocation.
template <typename Scalar>
[[nodiscard]] inline RegTerms<Scalar> regularization(const StepSignals<Scalar>& s, const RegParams<Scalar>& p) noexcept {
  using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using CMap = Eigen::Map<const Vec>;
  const Eigen::Index n = s.num_joints > 0 ? s.num_joints : 0;
  Scalar da = Scalar(0), qd = Scalar(0), tau = Scalar(0), lim = Scalar(0);
  // Eigen reductions over maps of the caller's buffers (vectorized, no allocation).
  if (n > 0 && s.action != nullptr && s.prev_action != nullptr) {
    da = (CMap(s.action, n) - CMap(s.prev_action, n)).squaredNorm();
  }
  if (n > 0 && s.qd != nullptr) qd = CMap(s.qd, n).squaredNorm();
  if (n > 0 && s.tau != nullptr) tau = CMap(s.tau, n).squaredNorm();
  if (n > 0 && s.q != nullptr && s.q_lower != nullptr && s.q_upper != nullptr) {
    const CMap q(s.q, n);
    // [x]_+ as select(x < 0, 0, x): unlike cwiseMax(0) it lets a NaN q propagate instead of
    // reading it as "within limits".
    const auto up = (q - CMap(s.q_upper, n)).array();
    const auto lo = (CMap(s.q_lower, n) - q).array();
    lim = ((up < Scalar(0)).select(Scalar(0), up) + (lo < Scalar(0)).select(Scalar(0), lo)).sum();
  }
  RegTerms<Scalar> t;
  t.action_rate = p.w_action_rate * da;
  t.joint_vel = p.w_joint_vel * qd;
  t.torque = p.w_torque * tau;
  t.joint_limit = p.w_joint_limit * lim;
  const int contacts = s.num_undesired_contacts > 0 ? s.num_undesired_contacts : 0;
  t.collision = p.w_collision * static_cast<Scalar>(contacts);
  t.total = t.action_rate + t.joint_vel + t.torque + t.joint_limit + t.collision;
  return t;
}

/// Total reward, Eq. (1): R = R_task + R_TCG + ρ M_style - R_reg (reg_total ≥ 0 as returned by
/// regularization()).
template <typename Scalar>
[[nodiscard]] inline Scalar total_reward(Scalar task, Scalar tcg, Scalar rho, Scalar style, Scalar reg_total) noexcept {
  return task + tcg + rho * style - reg_total;
}

}  // namespace unirelo
