// unirelo/state.hpp — the privileged per-env, per-control-step signals the reward pipeline reads
// (the simulator state s_t of Sec. III-A), in the library's frame conventions (docs/conventions.md).
#pragma once

#include <array>
#include <cstdint>

#include "unirelo/core.hpp"

namespace unirelo {

/// Capacity of the fixed-size arrays in StepSignals. Fixed sizes keep the hot path allocation-free.
inline constexpr int kMaxFootCorners = 8;   ///< 4 sole corners per foot, left foot first.
inline constexpr int kMaxSupportSites = 16; ///< load-bearing candidates; sites 0 and 1 are the left and right foot.

namespace detail {
/// An array of zero vectors (Eigen's fixed-size vectors are not zeroed by their default constructor).
template <typename Scalar, std::size_t N>
[[nodiscard]] std::array<Vec3<Scalar>, N> zero_vec3_array() {
  std::array<Vec3<Scalar>, N> a;
  for (auto& v : a) v.setZero();
  return a;
}
}  // namespace detail

/// One environment's privileged signals after one control step (all in world frame W unless named
/// otherwise; SI units). A simulator fills this; the library never writes to it.
///
/// Joint-space quantities are not copied: they are pointers into the caller's contiguous buffers of
/// length `num_joints` (nullptr is allowed only when `num_joints == 0`).
template <typename Scalar>
struct StepSignals {
  // --- terrain -------------------------------------------------------------------------------
  Terrain terrain = Terrain::kFlat;               ///< terrain class ξ.
  Vec3<Scalar> n_W = Vec3<Scalar>::UnitZ();       ///< local terrain normal n_ξ^w (unit, out of the ground).
  Vec3<Scalar> g_W{Scalar(0), Scalar(0), Scalar(-9.81)};  ///< gravity vector (direction is what matters).

  // --- base / CoM ----------------------------------------------------------------------------
  Mat3<Scalar> R_WB = Mat3<Scalar>::Identity();   ///< base (pelvis) orientation.
  Scalar h = Scalar(0);                           ///< terrain-relative base height h_ξ [m], along n_W.
  Scalar o = Scalar(1);                           ///< uprightness o_t = n_Wᵀ z_B ∈ [-1, 1].
  Vec3<Scalar> p_WC = Vec3<Scalar>::Zero();       ///< whole-body CoM position.
  Vec3<Scalar> v_WR = Vec3<Scalar>::Zero();       ///< root (base) linear velocity.
  Vec3<Scalar> w_WR = Vec3<Scalar>::Zero();       ///< root (base) angular velocity.

  // --- support -------------------------------------------------------------------------------
  int num_corners = 0;                            ///< foot-contact corners reported (≤ kMaxFootCorners; the pipeline reads at most the array).
  std::array<Vec3<Scalar>, kMaxFootCorners> p_WFc = detail::zero_vec3_array<Scalar, kMaxFootCorners>();   ///< corner positions.
  std::array<bool, kMaxFootCorners> corner_active{};   ///< corner in contact (set 𝒞_t).
  int num_sites = 0;                              ///< support sites reported (≤ kMaxSupportSites).
  std::array<Vec3<Scalar>, kMaxSupportSites> p_WS = detail::zero_vec3_array<Scalar, kMaxSupportSites>();   ///< site positions (0: left foot, 1: right foot).
  std::array<Vec3<Scalar>, kMaxSupportSites> f_WS = detail::zero_vec3_array<Scalar, kMaxSupportSites>();   ///< world contact force on each site [N].
  std::array<Vec3<Scalar>, 2> v_WF = detail::zero_vec3_array<Scalar, 2>();             ///< left / right foot linear velocity.
  std::array<Scalar, 2> knee{};                   ///< left / right knee angle [rad].

  // --- command (heading frame, see docs/conventions.md) ---------------------------------------
  Vec3<Scalar> command = Vec3<Scalar>::Zero();    ///< u_t = [v_x^cmd, v_y^cmd, ω_z^cmd].

  // --- joint space (caller-owned) ----------------------------------------------------------------
  int num_joints = 0;
  const Scalar* q = nullptr;            ///< joint positions [rad].
  const Scalar* qd = nullptr;           ///< joint velocities [rad/s].
  const Scalar* tau = nullptr;          ///< applied joint torques [N m].
  const Scalar* action = nullptr;       ///< a_t.
  const Scalar* prev_action = nullptr;  ///< a_{t-1}.
  const Scalar* q_lower = nullptr;      ///< soft lower joint limits [rad].
  const Scalar* q_upper = nullptr;      ///< soft upper joint limits [rad].
  int num_undesired_contacts = 0;       ///< bodies other than feet/hands touching terrain *after* upright.
};

}  // namespace unirelo
