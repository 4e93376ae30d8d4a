// policy.hpp (eval-internal) — the policies the evaluator can run: TorchScript exports of the trainer,
// the `zero` and `untrained` sanity policies, and the joint-map adapter that lets a policy with fewer
// actuated joints drive the 29-DoF G1 (unmapped joints get action 0 → PD to their default angle).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "eval/eval.hpp"
#include "g1sim/g1sim.hpp"

namespace unirelo::eval {

inline constexpr int kSimJoints = 29;

/// Maps a policy's K outputs onto the 29 sim joints: a_sim[joint[k]] = offset[k] + gain[k]·a_pol[k],
/// every other joint gets 0 (its PD target is the sim's default angle). The affine part converts a
/// policy trained with other default angles d_p / action scale s_p to the sim's d_s / s_s:
/// d_s + s_s·a_sim = d_p + s_p·a_pol ⇒ offset = (d_p - d_s)/s_s, gain = s_p/s_s.
struct JointMap {
  std::vector<int> joint;      ///< sim joint index of each policy output, size K ≤ 29, distinct.
  std::vector<float> offset;   ///< size K.
  std::vector<float> gain;     ///< size K.
  /// Policy input = sim observation rows obs_rows[i] (empty → the whole observation column).
  std::vector<int> obs_rows;

  [[nodiscard]] static JointMap identity();
  [[nodiscard]] int size() const noexcept { return static_cast<int>(joint.size()); }
  /// Scatter n policy outputs (row-major n × K) into sim actions (29 × n column-major = n × 29 row-major).
  void scatter(const float* a_pol, int n, float* a_sim) const;
  /// Whether any joint has an offset or a gain ≠ 1 (a policy trained with other defaults/scale).
  [[nodiscard]] bool maps_actions() const noexcept;
  /// In n full observations (obs_dim each), turns the previous-action rows of every history frame
  /// from sim units a_sim back into the policy's a_pol = (a_sim − offset) / gain, so a policy trained
  /// with action scale s_p sees the previous actions it produced.
  void unmap_previous_actions(float* obs, int obs_dim, int n) const;
  /// Gather n observations (obs_dim per env, contiguous) into the policy input (n × obs_rows).
  void gather(const float* obs, int obs_dim, int n, float* in) const;
};

/// Joint indices of a joint-name list (names as in g1sim::joint_names(), with or without "_joint").
/// @throws std::invalid_argument naming an unknown or repeated joint.
[[nodiscard]] std::vector<int> joint_indices(const std::vector<std::string>& names);

/// The 23 joints of the common "23-DoF G1" interface: all but the six wrist joints (19-21, 26-28).
[[nodiscard]] std::vector<int> g1_23dof_joints();

/// The sim observation rows that describe only `joints`: per history frame, q and q̇ of those joints,
/// g_b, ω_b, a_{t-1} of those joints, the command (the frame layout of g1sim, newest frame first).
[[nodiscard]] std::vector<int> joint_subset_obs_rows(const std::vector<int>& joints);

/// A batched policy: observations (obs_dim() × n, one column per env) → sim actions (29 × n).
class Policy {
 public:
  virtual ~Policy() = default;
  virtual void act(const float* obs, int n, float* actions) = 0;
  /// The gait clock the policy was trained with (its sidecar's "gait_clock"; off for the paper's
  /// observation): the evaluator's envs for this policy run the same clock.
  [[nodiscard]] virtual g1sim::GaitClock gait_clock() const { return {}; }
  /// Rows of one observation column this policy reads: kObsDim, + kClockDim with a gait clock.
  [[nodiscard]] int obs_dim() const { return g1sim::kObsDim + (gait_clock().enabled ? g1sim::kClockDim : 0); }
  [[nodiscard]] virtual std::string describe() const = 0;
  /// A row label suggested by the policy itself (the sidecar's "variant"), or "".
  [[nodiscard]] virtual std::string label_hint() const { return ""; }
};

/// Zero action for every joint (each joint tracks its default angle by PD).
[[nodiscard]] std::unique_ptr<Policy> make_zero_policy();
/// A freshly initialised MLP (kObsDim → 256 → 128 → 29, ELU), weights from a fixed-seed RNG
/// (uniform ±1/√fan_in like torch.nn.Linear; output layer scaled by 0.01 like a PPO actor head).
[[nodiscard]] std::unique_ptr<Policy> make_untrained_policy(std::uint64_t seed);
/// A TorchScript module (input float [n, D], output [n, K]) with its sidecar JSON (optional for
/// K = 29, D = kObsDim). When the sidecar records "policy_fnv1a64" (what `unirelo export` writes),
/// the file's FNV-1a 64 checksum must match it before the module is loaded.
/// @throws std::runtime_error with the file name and the reason (a checksum mismatch names both
///   checksums and sizes).
[[nodiscard]] std::unique_ptr<Policy> load_torchscript_policy(const std::string& path);
/// An actor exported as ONNX by `unirelo export` (policy.onnx; its graph only, read without a general
/// ONNX runtime) with the same sidecar as the TorchScript file. @throws std::runtime_error naming the
/// file and what differs.
[[nodiscard]] std::unique_ptr<Policy> load_onnx_policy(const std::string& path);
/// Dispatch on PolicySpec::source ("zero", "untrained", a .onnx file, or a TorchScript file).
[[nodiscard]] std::unique_ptr<Policy> make_policy(const PolicySpec& spec);

/// The sidecar file of a TorchScript path: `<path>.json` if it exists, else `<stem>.json`, else "".
[[nodiscard]] std::string sidecar_path(const std::string& path);

}  // namespace unirelo::eval
