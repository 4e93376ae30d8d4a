// unirelo/amp.hpp — least-squares AMP pieces: the per-branch reward (Eq. 3), gated style fusion
// (Eq. 4), the framework-agnostic discriminator objective with gated policy samples (Eq. 5) plus its
// gradient penalty, and AmpHistory, the per-env ring buffer of AMP frames that yields the H = 1/5/10
// windows z_{t-H+1:t} without copying. Eigen/Core only.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "unirelo/core.hpp"
#include "unirelo/gates.hpp"

namespace unirelo {

/// Weights of the AMP objective that the paper leaves open (see docs/parameters.md).
template <typename Scalar>
struct AmpParams {
  Scalar rho = Scalar(1);   ///< ρ of Eq. (1): weight of M_style in the total reward.
  Scalar w_gp = Scalar(10); ///< gradient-penalty weight of the LSGAN AMP objective (Peng et al. 2021).
};

/// Least-squares AMP reward of one branch, Eq. (3):
///   r(φ) = max(0, 1 - (φ - 1)² / 4) ∈ [0, 1],
/// 1 at φ = 1 (reference-like), 0 for φ ≤ -1 or φ ≥ 3. NaN φ → 0 (a diverged discriminator gives
/// no style reward rather than poisoning the return); ±inf → 0.
template <typename Scalar>
[[nodiscard]] inline Scalar branch_reward(Scalar phi) noexcept {
  const Scalar d = phi - Scalar(1);
  const Scalar r = Scalar(1) - Scalar(0.25) * d * d;
  return r > Scalar(0) ? r : Scalar(0);  // NaN compares false → 0
}

/// dr/dφ of Eq. (3): -(φ - 1)/2 for φ ∈ (-1, 3), 0 outside (and at the kinks ±, and for NaN).
template <typename Scalar>
[[nodiscard]] inline Scalar branch_reward_grad(Scalar phi) noexcept {
  if (!(phi > Scalar(-1) && phi < Scalar(3))) return Scalar(0);
  return Scalar(-0.5) * (phi - Scalar(1));
}

/// The three branch rewards [r(φ_frame), r(φ_seq), r(φ_gait)].
template <typename Scalar>
[[nodiscard]] inline Vec3<Scalar> branch_rewards(const Vec3<Scalar>& phi) noexcept {
  return Vec3<Scalar>(branch_reward(phi[0]), branch_reward(phi[1]), branch_reward(phi[2]));
}

/// Gated motion-prior reward, Eq. (4): M_style = Σ_i g_i r(φ_i). With g from gates() /
/// gate_weights() (non-negative, summing to one) the result lies in [0, 1]. NaN φ_i contribute 0.
template <typename Scalar>
[[nodiscard]] inline Scalar style_reward(const Vec3<Scalar>& g, const Vec3<Scalar>& phi) noexcept {
  return g[0] * branch_reward(phi[0]) + g[1] * branch_reward(phi[1]) + g[2] * branch_reward(phi[2]);
}

// --------------------------------------------------------------------------------------------------
// Discriminator objective (framework-agnostic: the caller runs the network, we return value and
// d loss / d φ per sample so any autograd can continue with loss.backward(grad)).
// --------------------------------------------------------------------------------------------------

/// Value of one branch's least-squares discriminator objective and its parts.
template <typename Scalar>
struct LsqLoss {
  Scalar reference = Scalar(0);  ///< mean_k (φ_ref,k - 1)².
  Scalar policy = Scalar(0);     ///< (1/N_π) Σ_k w_k (φ_π,k + 1)²  (Eq. 5).
  Scalar total = Scalar(0);      ///< reference + policy.
};

/// Reference part of the LSGAN AMP objective (unweighted, as the paper states):
///   L_ref = (1/N) Σ_k (φ_k - 1)²,   ∂L_ref/∂φ_k = 2(φ_k - 1)/N.
/// `grad` (length n) may be nullptr (a plain `nullptr` is accepted). n == 0 → 0 and nothing written. Non-finite φ propagate into
/// the value and gradient on purpose (masking a diverged discriminator would hide the fault).
/// Hot kernel: no throw, no allocation (n < 0 is treated as 0).
template <typename Scalar>
[[nodiscard]] inline Scalar lsq_reference_loss(const Scalar* phi, int n, detail::NonDeduced<Scalar>* grad) noexcept {
  if (n <= 0) return Scalar(0);
  const Scalar inv_n = Scalar(1) / static_cast<Scalar>(n);
  Scalar sum = Scalar(0);
  for (int k = 0; k < n; ++k) {
    const Scalar d = phi[k] - Scalar(1);
    sum += d * d;
    if (grad != nullptr) grad[k] = Scalar(2) * d * inv_n;
  }
  return sum * inv_n;
}

/// Gated policy part of branch i, Eq. (5): L_π = E[g_i(α) (φ + 1)²] estimated as
///   L_π = (1/N) Σ_k w_k (φ_k + 1)²,   ∂L_π/∂φ_k = 2 w_k (φ_k + 1)/N,
/// with w_k = g_i(α_k) (see gated_policy_weights()). We divide by the batch size N, not by Σ w:
/// Eq. (5) is an expectation over the policy buffer of the product g·(φ+1)², so a branch whose phase
/// is rare in the buffer gets a proportionally small policy term — that is exactly the
/// specialization the gates are meant to produce. (Dividing by Σ w would give each branch the same
/// policy-term scale regardless of how much of the buffer belongs to its phase.)
/// `weight == nullptr` means all weights 1 (plain LSGAN). `grad` may be nullptr, and then no gradient
/// is computed; both accept a plain `nullptr` (Scalar is deduced from `phi` only). n ≤ 0 → 0.
/// Non-finite inputs propagate (see lsq_reference_loss()).
template <typename Scalar>
[[nodiscard]] inline Scalar lsq_policy_loss(const Scalar* phi, const detail::NonDeduced<Scalar>* weight, int n,
                                            detail::NonDeduced<Scalar>* grad) noexcept {
  if (n <= 0) return Scalar(0);
  const Scalar inv_n = Scalar(1) / static_cast<Scalar>(n);
  Scalar sum = Scalar(0);
  for (int k = 0; k < n; ++k) {
    const Scalar w = weight != nullptr ? weight[k] : Scalar(1);
    const Scalar d = phi[k] + Scalar(1);
    sum += w * d * d;
    if (grad != nullptr) grad[k] = Scalar(2) * w * d * inv_n;
  }
  return sum * inv_n;
}

/// Both parts of branch i's objective: L_i = L_ref + L_π (reference batch of n_ref samples,
/// policy batch of n_pi samples with weights w). Gradient buffers may be nullptr.
template <typename Scalar>
[[nodiscard]] inline LsqLoss<Scalar> lsq_discriminator_loss(const Scalar* phi_ref, int n_ref,
                                                            const Scalar* phi_pi,
                                                            const detail::NonDeduced<Scalar>* w_pi, int n_pi,
                                                            detail::NonDeduced<Scalar>* grad_ref,
                                                            detail::NonDeduced<Scalar>* grad_pi) noexcept {
  LsqLoss<Scalar> out;
  out.reference = lsq_reference_loss(phi_ref, n_ref, grad_ref);
  out.policy = lsq_policy_loss(phi_pi, w_pi, n_pi, grad_pi);
  out.total = out.reference + out.policy;
  return out;
}

/// Per-sample policy weights of slot `branch` for Eq. (5): out[k] = gate_weights(α_k, mode)[branch].
/// branch outside [0, 3) → all zeros. Hot kernel: no throw, no allocation.
template <typename Scalar>
inline void gated_policy_weights(const Scalar* alpha, int n, int branch, GateMode mode,
                                 Scalar* out) noexcept {
  for (int k = 0; k < n; ++k) {
    out[k] = (branch >= 0 && branch < kNumBranches) ? gate_weights(alpha[k], mode)[branch] : Scalar(0);
  }
}

/// Gradient penalty of the LSGAN AMP objective on the reference samples:
///   L_gp = (w_gp / 2) · (1/N) Σ_k ||∇_z φ(z_k)||²,   ∂L_gp/∂(∇φ)_{kj} = w_gp (∇φ)_{kj} / N,
/// where `grad_phi` holds the per-sample input gradients as an n × d ROW-MAJOR block (sample k's
/// gradient at grad_phi[k*d .. k*d+d), i.e. a contiguous torch tensor of shape [n, d]). `d_out`
/// (same layout) may be nullptr. n ≤ 0 or d ≤ 0 → 0, nothing written.
template <typename Scalar>
[[nodiscard]] inline Scalar gradient_penalty(const Scalar* grad_phi, int n, int d, Scalar w_gp,
                                             Scalar* d_out) noexcept {
  if (n <= 0 || d <= 0) return Scalar(0);
  const Scalar inv_n = Scalar(1) / static_cast<Scalar>(n);
  const Scalar scale = w_gp * inv_n;
  Scalar sum = Scalar(0);
  const std::ptrdiff_t total = static_cast<std::ptrdiff_t>(n) * d;
  for (std::ptrdiff_t i = 0; i < total; ++i) {
    sum += grad_phi[i] * grad_phi[i];
    if (d_out != nullptr) d_out[i] = scale * grad_phi[i];
  }
  return Scalar(0.5) * w_gp * sum * inv_n;
}

// --------------------------------------------------------------------------------------------------
// AmpHistory
// --------------------------------------------------------------------------------------------------

/// Per-env ring buffer of AMP frames z_t ∈ ℝ^D that yields any window z_{t-H+1:t} (H ≤ capacity)
/// as a contiguous D × H block, oldest frame first, without copying.
///
/// Layout: one contiguous column-major D × (2C·N) buffer allocated once in the constructor; env e
/// owns columns [2C·e, 2C·(e+1)). Each pushed frame is written twice, at ring slot s and s + C, so
/// the H most recent frames always occupy H consecutive columns.
///
/// Episode resets: reset(e, z0) fills all of env e's slots with copies of the new episode's first
/// frame. A window therefore never mixes two episodes: right after a reset the frames before the
/// start repeat z0 ("the robot held its initial pose"), which is what a discriminator can score
/// sensibly, instead of stitching the previous episode's last frames (a teleport the reference data
/// never contains) or zeros (an impossible pose). Before the first reset every slot is zero.
///
/// push / window / gather do not allocate. push and window are hot: they check their arguments
/// with UNIRELO_ASSERT only (debug); the constructor and gather throw on bad sizes.
template <typename Scalar>
class AmpHistory {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using ConstWindow = Eigen::Map<const Matrix>;

  /// @throws std::invalid_argument unless num_envs ≥ 1, frame_dim ≥ 1 and capacity ≥ 10
  ///         (the longest branch horizon).
  AmpHistory(int num_envs, int frame_dim, int capacity = 10)
      : num_envs_(num_envs), dim_(frame_dim), cap_(capacity) {
    UNIRELO_THROW_UNLESS(num_envs >= 1, "num_envs =", num_envs);
    UNIRELO_THROW_UNLESS(frame_dim >= 1, "frame_dim =", frame_dim);
    UNIRELO_THROW_UNLESS(capacity >= kBranchHorizon[2], "capacity =", capacity);
    data_.assign(static_cast<std::size_t>(frame_dim) * 2u * static_cast<std::size_t>(capacity) *
                     static_cast<std::size_t>(num_envs),
                 Scalar(0));
    latest_.assign(static_cast<std::size_t>(num_envs), capacity - 1);
  }

  [[nodiscard]] int num_envs() const noexcept { return num_envs_; }
  [[nodiscard]] int frame_dim() const noexcept { return dim_; }
  [[nodiscard]] int capacity() const noexcept { return cap_; }

  /// Appends frame z_t (frame_dim values) to env's history.
  void push(int env, const Scalar* frame) noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs_);
    int& s = latest_[static_cast<std::size_t>(env)];
    s = (s + 1 == cap_) ? 0 : s + 1;
    Scalar* a = slot(env, s);
    Scalar* b = slot(env, s + cap_);
    for (int i = 0; i < dim_; ++i) a[i] = b[i] = frame[i];
  }
  /// Eigen overload (a vector of size frame_dim).
  template <typename Derived>
  void push(int env, const Eigen::MatrixBase<Derived>& frame) noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs_);
    UNIRELO_ASSERT(frame.size() == dim_);
    int& s = latest_[static_cast<std::size_t>(env)];
    s = (s + 1 == cap_) ? 0 : s + 1;
    Scalar* a = slot(env, s);
    Scalar* b = slot(env, s + cap_);
    for (int i = 0; i < dim_; ++i) a[i] = b[i] = frame(i);
  }
  /// Pushes one frame per env: `frames` is D × N column-major (column e → env e).
  void push_all(const Scalar* frames) noexcept {
    for (int e = 0; e < num_envs_; ++e) push(e, frames + static_cast<std::ptrdiff_t>(e) * dim_);
  }

  /// Starts a new episode for env: every slot becomes first_frame (see the class comment).
  void reset(int env, const Scalar* first_frame) noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs_);
    for (int s = 0; s < 2 * cap_; ++s) {
      Scalar* p = slot(env, s);
      for (int i = 0; i < dim_; ++i) p[i] = first_frame[i];
    }
    latest_[static_cast<std::size_t>(env)] = cap_ - 1;
  }
  template <typename Derived>
  void reset(int env, const Eigen::MatrixBase<Derived>& first_frame) noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs_);
    UNIRELO_ASSERT(first_frame.size() == dim_);
    for (int s = 0; s < 2 * cap_; ++s) {
      Scalar* p = slot(env, s);
      for (int i = 0; i < dim_; ++i) p[i] = first_frame(i);
    }
    latest_[static_cast<std::size_t>(env)] = cap_ - 1;
  }

  /// The H most recent frames of env as a D × H map, column 0 oldest, column H-1 = latest push.
  /// Requires 1 ≤ H ≤ capacity (debug-asserted). The map aliases internal storage: it stays valid
  /// until the next push/reset of that env.
  [[nodiscard]] ConstWindow window(int env, int horizon) const noexcept {
    UNIRELO_ASSERT(env >= 0 && env < num_envs_);
    UNIRELO_ASSERT(horizon >= 1 && horizon <= cap_);
    const int start = latest_[static_cast<std::size_t>(env)] + cap_ - horizon + 1;  // ∈ [1, 2C-1]
    return ConstWindow(slot(env, start), dim_, horizon);
  }

  /// Writes every env's H-window flattened (oldest frame first, D values per frame) as column e of a
  /// (D·H) × N column-major block — the same memory as a contiguous row-major [N, D·H] tensor.
  /// @throws std::invalid_argument unless 1 ≤ H ≤ capacity, out_rows == D·H and out_cols == N.
  void gather(int horizon, Scalar* out, int out_rows, int out_cols) const {
    UNIRELO_THROW_UNLESS(horizon >= 1 && horizon <= cap_, "horizon =", horizon, "capacity =", cap_);
    UNIRELO_THROW_UNLESS(out_rows == dim_ * horizon && out_cols == num_envs_, "out =", out_rows, "x",
                         out_cols, "expected", dim_ * horizon, "x", num_envs_);
    const std::ptrdiff_t len = static_cast<std::ptrdiff_t>(dim_) * horizon;
    for (int e = 0; e < num_envs_; ++e) {
      const Scalar* src = window(e, horizon).data();
      Scalar* dst = out + len * e;
      for (std::ptrdiff_t i = 0; i < len; ++i) dst[i] = src[i];
    }
  }
  /// Eigen overload: `out` must already be (D·H) × N.
  void gather(int horizon, Eigen::Ref<Matrix> out) const {
    UNIRELO_THROW_UNLESS(out.innerStride() == 1 && out.outerStride() == out.rows(),
                         "out must be contiguous, outer stride =", out.outerStride());
    gather(horizon, out.data(), static_cast<int>(out.rows()), static_cast<int>(out.cols()));
  }

  /// Start and one-past-end of the internal buffer (for no-copy checks and zero-copy export).
  [[nodiscard]] const Scalar* buffer_begin() const noexcept { return data_.data(); }
  [[nodiscard]] const Scalar* buffer_end() const noexcept { return data_.data() + data_.size(); }

 private:
  [[nodiscard]] Scalar* slot(int env, int s) noexcept {
    return data_.data() + (static_cast<std::ptrdiff_t>(env) * 2 * cap_ + s) * dim_;
  }
  [[nodiscard]] const Scalar* slot(int env, int s) const noexcept {
    return data_.data() + (static_cast<std::ptrdiff_t>(env) * 2 * cap_ + s) * dim_;
  }

  int num_envs_;
  int dim_;
  int cap_;
  std::vector<Scalar> data_;   // D × 2C × N, allocated once
  std::vector<int> latest_;    // ring slot ∈ [0, C) of the most recent frame, per env
};

}  // namespace unirelo
