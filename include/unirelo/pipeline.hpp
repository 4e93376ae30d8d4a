// unirelo/pipeline.hpp — the whole per-env reward pipeline of Sec. III, StepSignals → every term:
// support margin (Eq. 6), feasibility (Eq. 7-8), recovery energy and progress (Eq. 9-10), TCG
// (Eq. 10), task (Eq. 11), gates (Eq. 2), regularization and the total reward (Eq. 1), with the style
// reward (Eq. 3-4) applied in a second stage once the discriminator outputs are known. Per-env and
// batched (one column per env, allocation-free) entry points.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "unirelo/amp.hpp"
#include "unirelo/core.hpp"
#include "unirelo/energy.hpp"
#include "unirelo/feasibility.hpp"
#include "unirelo/gates.hpp"
#include "unirelo/state.hpp"
#include "unirelo/support.hpp"
#include "unirelo/task.hpp"
#include "unirelo/terms.hpp"

namespace unirelo {

/// Every parameter of the reward pipeline.
template <typename Scalar>
struct PipelineParams {
  SupportParams<Scalar> support;
  FeasibilityParams<Scalar> feasibility;
  EnergyParams<Scalar> energy;
  TcgParams<Scalar> tcg;
  TaskParams<Scalar> task;
  RegParams<Scalar> reg;
  GateMode gate_mode = GateMode::kContinuous;
  Scalar rho = AmpParams<Scalar>{}.rho;  ///< ρ of Eq. (1), weight of M_style.
  /// false = the "w/o TCG" ablation: R_feas and the potential term are 0 (so R_TCG = 0), but the
  /// recovery energy E and the progress α are still computed (they drive the task blend and gates).
  bool use_tcg = true;

  /// Same as the free function validate(*this) (member form, as EnergyParams/TaskParams have).
  void validate() const;
};

/// @throws std::invalid_argument if any sub-parameter set is invalid or ρ is negative/non-finite.
template <typename Scalar>
void validate(const PipelineParams<Scalar>& p) {
  validate(p.support);
  validate(p.feasibility);
  p.energy.validate();
  p.task.validate();
  UNIRELO_THROW_UNLESS(std::isfinite(p.rho) && p.rho >= Scalar(0), "rho =", p.rho);
  UNIRELO_THROW_UNLESS(std::isfinite(p.tcg.lambda_pot) && std::isfinite(p.tcg.gamma), "lambda_pot =",
                       p.tcg.lambda_pot, "gamma =", p.tcg.gamma);
}

template <typename Scalar>
void PipelineParams<Scalar>::validate() const {
  unirelo::validate(*this);
}

/// Every term of one env's reward at one control step (plain data; see the kRow* layout for the
/// batched K×N output, one column per env).
template <typename Scalar>
struct RewardBreakdown {
  // Row layout of the batched output (one Scalar per row; ints and bools are stored as 0/1/count).
  static constexpr int kRowMargin = 0;       ///< m^sup [m] (Eq. 6).
  static constexpr int kRowNumContacts = 1;  ///< n^c.
  static constexpr int kRowZeta = 2;         ///< ζ.
  static constexpr int kRowKneeErr = 3;      ///< e^knee [rad²].
  static constexpr int kRowSlip = 4;         ///< e_slip [m²/s²].
  static constexpr int kRowDown = 5;         ///< e^down [m/s] (before χ_ξ).
  static constexpr int kRowErrors = 6;       ///< rows 6..11: e_ξ, ordered as RecoveryError.
  static constexpr int kRowEnergy = 12;      ///< E_ξ (Eq. 9).
  static constexpr int kRowAlpha = 13;       ///< α (Eq. 10).
  static constexpr int kRowViable = 14;      ///< 1 if E ≤ E_tol else 0.
  static constexpr int kRowFeas = 15;        ///< R^feas (Eq. 8), 0 without TCG.
  static constexpr int kRowPotential = 16;   ///< λ_pot (E_t − γ E_{t+1}), 0 without TCG.
  static constexpr int kRowTcg = 17;         ///< R^TCG = feas + potential.
  static constexpr int kRowRise = 18;        ///< R^rise.
  static constexpr int kRowCmd = 19;         ///< R^cmd.
  static constexpr int kRowTask = 20;        ///< R^task (Eq. 11).
  static constexpr int kRowGates = 21;       ///< rows 21..23: gate weights [frame, seq, gait].
  static constexpr int kRowStyle = 24;       ///< M^style (Eq. 4), filled by apply_style.
  static constexpr int kRowRegActionRate = 25;
  static constexpr int kRowRegJointVel = 26;
  static constexpr int kRowRegTorque = 27;
  static constexpr int kRowRegJointLimit = 28;
  static constexpr int kRowRegCollision = 29;
  static constexpr int kRowRegTotal = 30;    ///< R^reg ≥ 0 (subtracted).
  static constexpr int kRowTotal = 31;       ///< R_t (Eq. 1).
  static constexpr int kRows = 32;

  Scalar margin = Scalar(0);
  int n_c = 0;
  Scalar zeta = Scalar(0);
  Scalar knee_err = Scalar(0);
  Scalar slip = Scalar(0);
  Scalar down = Scalar(0);
  std::array<Scalar, 6> errors{};
  Scalar energy = Scalar(0);
  Scalar alpha = Scalar(0);
  bool viable = false;
  Scalar feas = Scalar(0);
  Scalar potential = Scalar(0);
  Scalar tcg = Scalar(0);
  Scalar rise = Scalar(0);
  Scalar cmd = Scalar(0);
  Scalar task = Scalar(0);
  std::array<Scalar, 3> gates{};
  Scalar style = Scalar(0);
  Scalar reg_action_rate = Scalar(0);
  Scalar reg_joint_vel = Scalar(0);
  Scalar reg_torque = Scalar(0);
  Scalar reg_joint_limit = Scalar(0);
  Scalar reg_collision = Scalar(0);
  Scalar reg_total = Scalar(0);
  Scalar total = Scalar(0);

  /// Writes the kRows values into col[0..kRows).
  void write_column(Scalar* col) const noexcept {
    col[kRowMargin] = margin;
    col[kRowNumContacts] = static_cast<Scalar>(n_c);
    col[kRowZeta] = zeta;
    col[kRowKneeErr] = knee_err;
    col[kRowSlip] = slip;
    col[kRowDown] = down;
    for (int i = 0; i < 6; ++i) col[kRowErrors + i] = errors[static_cast<std::size_t>(i)];
    col[kRowEnergy] = energy;
    col[kRowAlpha] = alpha;
    col[kRowViable] = viable ? Scalar(1) : Scalar(0);
    col[kRowFeas] = feas;
    col[kRowPotential] = potential;
    col[kRowTcg] = tcg;
    col[kRowRise] = rise;
    col[kRowCmd] = cmd;
    col[kRowTask] = task;
    for (int i = 0; i < 3; ++i) col[kRowGates + i] = gates[static_cast<std::size_t>(i)];
    col[kRowStyle] = style;
    col[kRowRegActionRate] = reg_action_rate;
    col[kRowRegJointVel] = reg_joint_vel;
    col[kRowRegTorque] = reg_torque;
    col[kRowRegJointLimit] = reg_joint_limit;
    col[kRowRegCollision] = reg_collision;
    col[kRowRegTotal] = reg_total;
    col[kRowTotal] = total;
  }

  /// Inverse of write_column (n_c and viable are recovered exactly: they were stored as small ints).
  /// A column that did not come from write_column is read safely: n_c is the count row rounded to
  /// the nearest integer and clamped to [0, INT_MAX], with NaN → 0 (a NaN cast to int would be
  /// undefined behaviour); viable is true only for a value above 1/2 (so NaN → false, as is_viable).
  [[nodiscard]] static RewardBreakdown read_column(const Scalar* col) noexcept {
    RewardBreakdown b;
    b.margin = col[kRowMargin];
    b.n_c = count_from(col[kRowNumContacts]);
    b.zeta = col[kRowZeta];
    b.knee_err = col[kRowKneeErr];
    b.slip = col[kRowSlip];
    b.down = col[kRowDown];
    for (int i = 0; i < 6; ++i) b.errors[static_cast<std::size_t>(i)] = col[kRowErrors + i];
    b.energy = col[kRowEnergy];
    b.alpha = col[kRowAlpha];
    b.viable = col[kRowViable] > Scalar(0.5);
    b.feas = col[kRowFeas];
    b.potential = col[kRowPotential];
    b.tcg = col[kRowTcg];
    b.rise = col[kRowRise];
    b.cmd = col[kRowCmd];
    b.task = col[kRowTask];
    for (int i = 0; i < 3; ++i) b.gates[static_cast<std::size_t>(i)] = col[kRowGates + i];
    b.style = col[kRowStyle];
    b.reg_action_rate = col[kRowRegActionRate];
    b.reg_joint_vel = col[kRowRegJointVel];
    b.reg_torque = col[kRowRegTorque];
    b.reg_joint_limit = col[kRowRegJointLimit];
    b.reg_collision = col[kRowRegCollision];
    b.reg_total = col[kRowRegTotal];
    b.total = col[kRowTotal];
    return b;
  }

 private:
  [[nodiscard]] static int count_from(Scalar v) noexcept {
    if (!(v > Scalar(0))) return 0;  // also NaN
    // 2^31 is exact in float and double; anything at or above it saturates.
    if (!(v < Scalar(2147483648.0))) return std::numeric_limits<int>::max();
    const double r = std::floor(static_cast<double>(v) + 0.5);
    return r >= 2147483647.0 ? std::numeric_limits<int>::max() : static_cast<int>(r);
  }
};

using RewardBreakdownf = RewardBreakdown<float>;
using RewardBreakdownd = RewardBreakdown<double>;
inline constexpr int kRewardRows = RewardBreakdown<double>::kRows;

/// Batched output: kRewardRows × N, column-major, one column per env. Its buffer is exactly a
/// row-major [N, kRewardRows] array, so torch::from_blob(ptr, {N, kRewardRows}) views it without a copy.
template <typename Scalar>
using RewardMatrixMap = Eigen::Map<Eigen::Matrix<Scalar, kRewardRows, Eigen::Dynamic>>;
/// Discriminator outputs φ = [φ_frame, φ_seq, φ_gait] for N envs: 3 × N, column-major.
template <typename Scalar>
using PhiMatrixMap = Eigen::Map<const Eigen::Matrix<Scalar, 3, Eigen::Dynamic>>;

/// Stage 1 without the potential term's state: every term except style, with `potential` given.
/// Used by evaluate(); exposed for callers that keep E_t themselves.
///
/// Timing: `s` holds the signals observed after the control step (s_{t+1}); E, α, R_feas, task and
/// gates are those of this state, and `potential` is λ_pot (E_prev − γ E) as returned by
/// PotentialTracker::step. When params.use_tcg is false, feas, potential and tcg are set to 0.
/// On return style = 0 and total = total_reward(task, tcg, ρ, 0, reg_total): the reward without the
/// motion prior (apply_style completes it). Never throws, never allocates.
template <typename Scalar>
void evaluate_with_potential(const StepSignals<Scalar>& s, Scalar potential, const PipelineParams<Scalar>& p,
                             RewardBreakdown<Scalar>& out) noexcept {
  const TangentFrame<Scalar> frame = make_tangent_frame<Scalar>(s.n_W);

  // Support margin (Eq. 6) over the active foot corners, optionally with load-bearing non-foot sites.
  // StepSignals stores at most kMaxFootCorners corners, so a larger count cannot point at data: it is
  // read as the array size (support_margin itself takes any count; a simulator with more contacts
  // per foot calls it on its own buffers).
  const int nc = std::min(std::max(s.num_corners, 0), kMaxFootCorners);
  SupportResult<Scalar> sup;
  if (p.support.include_nonfoot_sites) {
    std::array<bool, kMaxSupportSites> site_on{};
    const int ns = std::min(std::max(s.num_sites, 0), kMaxSupportSites);
    for (int j = 2; j < ns; ++j)
      site_on[static_cast<std::size_t>(j)] =
          load_bearing(s.f_WS[static_cast<std::size_t>(j)], frame.n, p.feasibility.f_n_min);
    sup = support_margin(frame, s.p_WFc.data(), s.corner_active.data(), nc, s.p_WC, p.support, s.p_WS.data(),
                         site_on.data(), ns);
  } else {
    sup = support_margin(frame, s.p_WFc.data(), s.corner_active.data(), nc, s.p_WC, p.support);
  }
  out.margin = sup.margin;

  // Feasibility (Eq. 7-8).
  const FeasibilityResult<Scalar> fr = feasibility(s, frame, sup.margin, p.feasibility);
  out.n_c = fr.n_c;
  out.zeta = fr.zeta;
  out.knee_err = fr.knee_err;
  out.slip = fr.slip;
  out.down = fr.down;

  // Energy and progress (Eq. 9-10).
  RecoveryErrorInputs<Scalar> ei;
  ei.margin = sup.margin;
  ei.knee_err = fr.knee_err;
  ei.slip = fr.slip;
  ei.h = s.h;
  ei.o = s.o;
  ei.down = fr.down;
  const Eigen::Matrix<Scalar, 6, 1> e = recovery_errors(ei, s.terrain, p.energy);
  for (int i = 0; i < 6; ++i) out.errors[static_cast<std::size_t>(i)] = e[i];
  out.energy = recovery_energy(e, p.energy);
  out.alpha = progress(out.energy, p.energy);
  out.viable = is_viable(out.energy, p.energy);

  // TCG (Eq. 10).
  out.feas = p.use_tcg ? fr.feas : Scalar(0);
  out.potential = p.use_tcg ? potential : Scalar(0);
  out.tcg = out.feas + out.potential;

  // Task (Eq. 11).
  out.rise = rise_reward(s.h, s.o, p.task);
  out.cmd = command_reward(s.v_WR, s.w_WR, frame.n, s.R_WB, s.command, p.task);
  out.task = task_reward(out.alpha, out.rise, out.cmd, p.task.blend);

  // Gates (Eq. 2).
  const Vec3<Scalar> g = gate_weights(out.alpha, p.gate_mode);
  for (int i = 0; i < 3; ++i) out.gates[static_cast<std::size_t>(i)] = g[i];

  // Regularization and the style-free total (Eq. 1).
  const RegTerms<Scalar> reg = regularization(s, p.reg);
  out.reg_action_rate = reg.action_rate;
  out.reg_joint_vel = reg.joint_vel;
  out.reg_torque = reg.torque;
  out.reg_joint_limit = reg.joint_limit;
  out.reg_collision = reg.collision;
  out.reg_total = reg.total;
  out.style = Scalar(0);
  out.total = total_reward(out.task, out.tcg, p.rho, Scalar(0), out.reg_total);
}

/// Stage 1 for env `env`: evaluate_with_potential with the potential term taken from (and the
/// energy recorded in) `tracker`. The tracker is stepped even when use_tcg is false, so switching
/// the ablation never leaves a stale E_prev. Touches only tracker entry `env`, so calls on disjoint
/// envs may run concurrently. `env` must be in [0, tracker.num_envs()) (debug-asserted).
template <typename Scalar>
void evaluate(const StepSignals<Scalar>& s, PotentialTracker<Scalar>& tracker, int env,
              const PipelineParams<Scalar>& p, RewardBreakdown<Scalar>& out) noexcept {
  evaluate_with_potential(s, Scalar(0), p, out);
  const Scalar pot = tracker.step(env, out.energy, p.tcg);
  if (p.use_tcg) {
    out.potential = pot;
    out.tcg = out.feas + out.potential;
    out.total = total_reward(out.task, out.tcg, p.rho, Scalar(0), out.reg_total);
  }
}

/// Stage 2: M_style = Σ_i g_i r(φ_i) (Eq. 3-4) with the gates of stage 1, and the total reward of
/// Eq. (1) R = R_task + R_TCG + ρ M_style − R_reg. `phi` = [φ_frame, φ_seq, φ_gait].
template <typename Scalar>
void apply_style(const Vec3<Scalar>& phi, const PipelineParams<Scalar>& p, RewardBreakdown<Scalar>& out) noexcept {
  const Vec3<Scalar> g(out.gates[0], out.gates[1], out.gates[2]);
  out.style = style_reward(g, phi);
  out.total = total_reward(out.task, out.tcg, p.rho, out.style, out.reg_total);
}

// ------------------------------------------------------------------------------------------------
// Batched entry points: env e reads signals[e], tracker entry e, writes out.col(e).
// Each call handles envs [begin, end); calls on disjoint ranges may run on different threads.
// ------------------------------------------------------------------------------------------------

/// Stage 1 for envs [begin, end) of a contiguous StepSignals array (what the simulator produces;
/// joint arrays are reached through the per-env pointers). Column e of `out` is bit-identical to
/// evaluate(signals[e], tracker, e, p, ·).write_column.
/// @throws std::invalid_argument unless 0 ≤ begin ≤ end ≤ min(out.cols(), tracker.num_envs()) and
///         signals is non-null when the range is non-empty. Allocation-free.
template <typename Scalar>
void evaluate_batch(const StepSignals<Scalar>* signals, int begin, int end, PotentialTracker<Scalar>& tracker,
                    const PipelineParams<Scalar>& p, RewardMatrixMap<Scalar> out) {
  UNIRELO_THROW_UNLESS(begin >= 0 && begin <= end && end <= out.cols() && end <= tracker.num_envs(), "begin =", begin,
                       "end =", end, "out.cols() =", out.cols(), "tracker envs =", tracker.num_envs());
  UNIRELO_THROW_UNLESS(signals != nullptr || begin == end, "signals is null for a non-empty range");
  RewardBreakdown<Scalar> b;
  for (int e = begin; e < end; ++e) {
    evaluate(signals[e], tracker, e, p, b);
    b.write_column(out.col(e).data());
  }
}

/// Stage 1 for envs [begin, end) whose signals are not in one contiguous array (e.g. each
/// StepSignals embedded in a simulator's per-env struct): `signals_at(e)` must return a
/// `const StepSignals<Scalar>&` for env e. Otherwise identical to evaluate_batch (same checks,
/// same bit-exact columns).
template <typename Scalar, typename SignalsAt>
void evaluate_batch_by(SignalsAt&& signals_at, int begin, int end, PotentialTracker<Scalar>& tracker,
                       const PipelineParams<Scalar>& p, RewardMatrixMap<Scalar> out) {
  UNIRELO_THROW_UNLESS(begin >= 0 && begin <= end && end <= out.cols() && end <= tracker.num_envs(), "begin =", begin,
                       "end =", end, "out.cols() =", out.cols(), "tracker envs =", tracker.num_envs());
  RewardBreakdown<Scalar> b;
  for (int e = begin; e < end; ++e) {
    const StepSignals<Scalar>& s = signals_at(e);
    evaluate(s, tracker, e, p, b);
    b.write_column(out.col(e).data());
  }
}

/// Structure-of-arrays view of N envs' signals, for producers that keep each signal in its own
/// batch tensor. Every pointer is the data of a column-major R × N matrix, one column per env (what
/// `Eigen::Map<const Eigen::Matrix<Scalar, R, Eigen::Dynamic>>(ptr, R, N)` views, and the layout of
/// a row-major torch tensor of shape [N, R]); R is given per field. Fields mirror StepSignals.
template <typename Scalar>
struct BatchSignalsView {
  int num_envs = 0;
  // --- required ------------------------------------------------------------------------------
  const std::uint8_t* terrain = nullptr;        ///< 1 × N, Terrain values 0..3.
  const Scalar* n_W = nullptr;                  ///< 3 × N.
  const Scalar* R_WB = nullptr;                 ///< 9 × N, each column a column-major 3 × 3.
  const Scalar* h = nullptr;                    ///< 1 × N.
  const Scalar* o = nullptr;                    ///< 1 × N.
  const Scalar* p_WC = nullptr;                 ///< 3 × N.
  const Scalar* v_WR = nullptr;                 ///< 3 × N.
  const Scalar* w_WR = nullptr;                 ///< 3 × N.
  const Scalar* p_WFc = nullptr;                ///< 24 × N: 8 corners × (x, y, z).
  const std::uint8_t* corner_active = nullptr;  ///< 8 × N, 0/1.
  const Scalar* f_WS = nullptr;                 ///< 48 × N: 16 sites × (x, y, z).
  const Scalar* v_WF = nullptr;                 ///< 6 × N: left, right foot.
  const Scalar* knee = nullptr;                 ///< 2 × N: left, right.
  const Scalar* command = nullptr;              ///< 3 × N.
  // --- optional (nullptr → the StepSignals default) ------------------------------------------
  const Scalar* g_W = nullptr;                  ///< 3 × N; null → (0, 0, −9.81).
  const Scalar* p_WS = nullptr;                 ///< 48 × N; null → zeros (read only with include_nonfoot_sites).
  const int* num_corners = nullptr;             ///< 1 × N; null → kMaxFootCorners.
  const int* num_sites = nullptr;               ///< 1 × N; null → kMaxSupportSites.
  const int* num_undesired_contacts = nullptr;  ///< 1 × N; null → 0.
  int num_joints = 0;
  const Scalar* q = nullptr;                    ///< num_joints × N (each joint array likewise).
  const Scalar* qd = nullptr;
  const Scalar* tau = nullptr;
  const Scalar* action = nullptr;
  const Scalar* prev_action = nullptr;
  const Scalar* q_lower = nullptr;              ///< num_joints, shared by all envs.
  const Scalar* q_upper = nullptr;              ///< num_joints, shared by all envs.
};

/// Copies env e of a BatchSignalsView into a StepSignals (joint pointers point into the view's
/// buffers). No checks, no allocation; e must be in [0, view.num_envs).
template <typename Scalar>
void gather(const BatchSignalsView<Scalar>& v, int e, StepSignals<Scalar>& s) noexcept {
  const auto col = [e](const Scalar* base, int rows) { return base + static_cast<std::ptrdiff_t>(e) * rows; };
  const auto vec3 = [](const Scalar* c) { return Vec3<Scalar>(c[0], c[1], c[2]); };
  s.terrain = static_cast<Terrain>(v.terrain[e]);
  s.n_W = vec3(col(v.n_W, 3));
  s.g_W = v.g_W != nullptr ? vec3(col(v.g_W, 3)) : Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(-9.81));
  s.R_WB = Eigen::Map<const Mat3<Scalar>>(col(v.R_WB, 9));
  s.h = v.h[e];
  s.o = v.o[e];
  s.p_WC = vec3(col(v.p_WC, 3));
  s.v_WR = vec3(col(v.v_WR, 3));
  s.w_WR = vec3(col(v.w_WR, 3));
  s.num_corners = v.num_corners != nullptr ? v.num_corners[e] : kMaxFootCorners;
  const Scalar* pc = col(v.p_WFc, 3 * kMaxFootCorners);
  const std::uint8_t* ca = v.corner_active + static_cast<std::ptrdiff_t>(e) * kMaxFootCorners;
  for (int i = 0; i < kMaxFootCorners; ++i) {
    s.p_WFc[static_cast<std::size_t>(i)] = vec3(pc + 3 * i);
    s.corner_active[static_cast<std::size_t>(i)] = ca[i] != 0;
  }
  s.num_sites = v.num_sites != nullptr ? v.num_sites[e] : kMaxSupportSites;
  const Scalar* fs = col(v.f_WS, 3 * kMaxSupportSites);
  const Scalar* ps = v.p_WS != nullptr ? col(v.p_WS, 3 * kMaxSupportSites) : nullptr;
  for (int j = 0; j < kMaxSupportSites; ++j) {
    s.f_WS[static_cast<std::size_t>(j)] = vec3(fs + 3 * j);
    s.p_WS[static_cast<std::size_t>(j)] = ps != nullptr ? vec3(ps + 3 * j) : Vec3<Scalar>::Zero();
  }
  const Scalar* vf = col(v.v_WF, 6);
  s.v_WF[0] = vec3(vf);
  s.v_WF[1] = vec3(vf + 3);
  const Scalar* kn = col(v.knee, 2);
  s.knee = {kn[0], kn[1]};
  s.command = vec3(col(v.command, 3));
  s.num_joints = v.num_joints;
  const auto jcol = [&](const Scalar* base) { return base != nullptr ? col(base, v.num_joints) : nullptr; };
  s.q = jcol(v.q);
  s.qd = jcol(v.qd);
  s.tau = jcol(v.tau);
  s.action = jcol(v.action);
  s.prev_action = jcol(v.prev_action);
  s.q_lower = v.q_lower;
  s.q_upper = v.q_upper;
  s.num_undesired_contacts = v.num_undesired_contacts != nullptr ? v.num_undesired_contacts[e] : 0;
}

/// Stage 1 for envs [begin, end) of a structure-of-arrays view: gathers each env into a
/// StepSignals on the stack and evaluates it, so column e is bit-identical to the AoS path.
/// @throws std::invalid_argument unless 0 ≤ begin ≤ end ≤ min(view.num_envs, out.cols(),
///         tracker.num_envs()), num_joints ≥ 0, and (for a non-empty range) every required pointer is set.
template <typename Scalar>
void evaluate_batch(const BatchSignalsView<Scalar>& v, int begin, int end, PotentialTracker<Scalar>& tracker,
                    const PipelineParams<Scalar>& p, RewardMatrixMap<Scalar> out) {
  UNIRELO_THROW_UNLESS(begin >= 0 && begin <= end && end <= v.num_envs && end <= out.cols() &&
                           end <= tracker.num_envs(),
                       "begin =", begin, "end =", end, "view envs =", v.num_envs, "out.cols() =", out.cols(),
                       "tracker envs =", tracker.num_envs());
  UNIRELO_THROW_UNLESS(v.num_joints >= 0, "num_joints =", v.num_joints);
  const bool complete = v.terrain && v.n_W && v.R_WB && v.h && v.o && v.p_WC && v.v_WR && v.w_WR && v.p_WFc &&
                        v.corner_active && v.f_WS && v.v_WF && v.knee && v.command;
  UNIRELO_THROW_UNLESS(complete || begin == end, "BatchSignalsView: a required pointer is null");
  StepSignals<Scalar> s;
  RewardBreakdown<Scalar> b;
  for (int e = begin; e < end; ++e) {
    gather(v, e, s);
    evaluate(s, tracker, e, p, b);
    b.write_column(out.col(e).data());
  }
}

/// Stage 2 for envs [begin, end): reads gates, task, tcg and reg_total from column e of `out`, writes
/// style and total. Bit-identical to apply_style on the per-env breakdown.
/// @throws std::invalid_argument unless 0 ≤ begin ≤ end ≤ min(out.cols(), phi.cols()).
template <typename Scalar>
void apply_style_batch(PhiMatrixMap<Scalar> phi, int begin, int end, const PipelineParams<Scalar>& p,
                       RewardMatrixMap<Scalar> out) {
  UNIRELO_THROW_UNLESS(begin >= 0 && begin <= end && end <= out.cols() && end <= phi.cols(), "begin =", begin,
                       "end =", end, "out.cols() =", out.cols(), "phi.cols() =", phi.cols());
  using B = RewardBreakdown<Scalar>;
  for (int e = begin; e < end; ++e) {
    Scalar* col = out.col(e).data();
    const Vec3<Scalar> g(col[B::kRowGates], col[B::kRowGates + 1], col[B::kRowGates + 2]);
    const Vec3<Scalar> f = phi.col(e);
    col[B::kRowStyle] = style_reward(g, f);
    col[B::kRowTotal] = total_reward(col[B::kRowTask], col[B::kRowTcg], p.rho, col[B::kRowStyle], col[B::kRowRegTotal]);
  }
}

}  // namespace unirelo
