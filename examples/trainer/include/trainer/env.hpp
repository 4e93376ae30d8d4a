// trainer/env.hpp — what the trainer needs from a simulator, a reference-motion source and a reward
// stage. The real implementations wrap g1sim (examples/sim), the motion part (examples/motion) and
// the library's reward pipeline; tests and benchmarks use small fakes with the same interfaces.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "unirelo/core.hpp"
#include "unirelo/state.hpp"

namespace trainer {


/// An external wrench on one env's assist body (world frame, at the body's centre of mass).
struct Wrench {
  std::array<double, 3> force_W{0, 0, 0};   ///< [N]
  std::array<double, 3> torque_W{0, 0, 0};  ///< [N m]
};

/// Base pose and twist plus joint state of one robot (what recorders read and reference-state
/// starts write). Quaternion order w, x, y, z; velocities in the world frame.
struct RobotState {
  std::array<double, 3> p_WB{0, 0, 0};
  std::array<double, 4> quat_WB{1, 0, 0, 0};
  std::array<double, 3> v_WB{0, 0, 0};
  std::array<double, 3> w_WB{0, 0, 0};
  std::vector<double> q, qd;
  std::uint32_t contact_mask = 0;  ///< bit b: body b touches the terrain (backend's body order).
};

/// How to start one episode. Exactly one start kind: a reference-clip frame (clip ≥ 0), else the
/// standing pose (template_index = −1), else fallen-pose template template_index.
struct ResetRequest {
  unirelo::Terrain terrain = unirelo::Terrain::kFlat;
  int template_index = 0;                  ///< fallen-pose template j (−1 = standing pose).
  std::array<double, 3> command{0, 0, 0};  ///< u = [v_x, v_y, ω_z] in the heading frame H.
  std::uint64_t seed = 0;
  /// Reference-state start (a curriculum aid, StartConfig): the frame at `phase` ∈ [0, 1] of get-up
  /// clip `clip`, placed on the terrain at rest. −1 = not a clip start.
  int clip = -1;
  double phase = 0;
};

/// One batched result, refreshed by every reset (that env's column) and step (all columns). Views
/// into buffers the env owns; valid until the env's next reset/step.
struct StepResult {
  int num_envs = 0;
  int actor_dim = 0;                 ///< rows of actor_obs
  int critic_dim = 0;                ///< rows of critic_obs (== actor_dim without a privileged group)
  int amp_dim = 0;                   ///< D of one AMP frame z
  const float* actor_obs = nullptr;  ///< actor_dim × N, column-major (env-contiguous)
  const float* critic_obs = nullptr; ///< critic_dim × N
  const float* amp_frames = nullptr; ///< amp_dim × N: each env's current AMP frame z
  std::vector<const unirelo::StepSignals<double>*> signals;  ///< privileged s_t per env
  std::vector<std::uint8_t> blew_up;  ///< the env blew up during the last step (and was reset)
  /// Gait-clock phase φ ∈ [0, 1) per env while its clock runs, −1 while it is idle; empty when the
  /// env has no gait clock (a training aid: g1sim::GaitClock, env.gait_clock).
  std::vector<double> gait_phase;

  [[nodiscard]] const float* actor(int e) const { return actor_obs + static_cast<std::size_t>(e) * actor_dim; }
  [[nodiscard]] const float* critic(int e) const { return critic_obs + static_cast<std::size_t>(e) * critic_dim; }
  [[nodiscard]] const float* amp(int e) const { return amp_frames + static_cast<std::size_t>(e) * amp_dim; }
  [[nodiscard]] const unirelo::StepSignals<double>& sig(int e) const { return *signals[static_cast<std::size_t>(e)]; }
};

/// A batch of N environments stepped together at the control rate: one call per control step
/// returns everything the learner reads (the step contract).
class TrainEnv {
 public:
  virtual ~TrainEnv() = default;
  [[nodiscard]] virtual int num_envs() const = 0;
  [[nodiscard]] virtual int obs_dim() const = 0;                 ///< actor observation size
  [[nodiscard]] virtual int critic_obs_dim() const { return obs_dim(); }
  [[nodiscard]] virtual int action_dim() const = 0;
  [[nodiscard]] virtual int amp_dim() const = 0;      ///< D of one AMP frame z.
  [[nodiscard]] virtual int num_templates() const = 0;
  /// Posture class name of template j ("prone", "supine", "side", ...), for per-posture reports.
  [[nodiscard]] virtual std::string template_posture(int /*j*/) const { return "fallen"; }
  /// Reference get-up clips usable as reference-state starts (ResetRequest::clip); 0 = none.
  [[nodiscard]] virtual int num_start_clips() const { return 0; }
  [[nodiscard]] virtual std::string start_clip_name(int /*k*/) const { return {}; }
  [[nodiscard]] virtual double control_dt() const = 0;
  /// Name of AMP frame feature d (diagnostics such as run/amp_separation.csv); "f<d>" by default.
  [[nodiscard]] virtual std::string amp_feature_name(int d) const { return "f" + std::to_string(d); }
  /// Starts a new episode in env and refreshes its column of the result.
  virtual const StepResult& reset(int env, const ResetRequest& request) = 0;
  /// One control step. actions: action_dim × N column-major (env-contiguous); assist: null or N
  /// wrenches on each env's assist body, held over the step's physics substeps.
  virtual const StepResult& step(const float* actions, const Wrench* assist = nullptr) = 0;
  [[nodiscard]] virtual const StepResult& result() const = 0;
  /// Base pose, joints and contacts of env (recorders). @throws std::logic_error if unsupported.
  [[nodiscard]] virtual RobotState state(int /*env*/) const { throw std::logic_error("TrainEnv::state: not supported"); }
  [[nodiscard]] virtual long total_blowups() const = 0;
  /// JSON object with the deployment facts of the policy interface (joint names, default angles,
  /// action scale, gains, observation layout, control rate, history length) for `export`.
  [[nodiscard]] virtual std::string policy_metadata_json() const = 0;
  /// Optional exact state capture for bit-identical resume. The Bullet backend cannot (it returns
  /// false and the trainer resets every env on resume); the fake env can.
  virtual bool save_state(std::string* /*out*/) const { return false; }
  virtual bool load_state(const std::string& /*in*/) { return false; }
};

/// Reference AMP windows (the motion data set 𝓜).
class ReferenceSource {
 public:
  virtual ~ReferenceSource() = default;
  [[nodiscard]] virtual int amp_dim() const = 0;
  /// Writes `count` windows of `horizon` consecutive frames, row-major [count, horizon, D] (oldest
  /// frame first), drawn with the caller's 64-bit seed (the trainer owns all randomness).
  virtual void sample(int horizon, int count, std::uint64_t seed, float* out) = 0;
  /// A few frames for the AMP normalizer's initial statistics (row-major [n, D]).
  virtual void sample_frames(int count, std::uint64_t seed, float* out) { sample(1, count, seed, out); }
};

/// The reward pipeline of Eq. (1) in two stages per control step: evaluate() everything that needs
/// only the simulator signals (α, task, TCG, regularization), then apply_style() with the
/// discriminators' outputs Φ_i on the current windows.
class RewardStage {
 public:
  virtual ~RewardStage() = default;
  /// Names of the per-step terms logged (means over the batch per iteration).
  [[nodiscard]] virtual std::vector<std::string> term_names() const = 0;
  virtual void evaluate(const StepResult& step) = 0;
  [[nodiscard]] virtual double alpha(int env) const = 0;
  /// phi: 3 values per env, env-major (phi[3e + i], i = frame, seq, gait; unused slots 0).
  virtual void apply_style(const float* phi) = 0;
  [[nodiscard]] virtual double total(int env) const = 0;
  [[nodiscard]] virtual double term(int env, int index) const = 0;
  /// Episode boundary of env: `start` is the env's result right after its reset, so start.sig(env)
  /// is the start state. The potential term's previous energy becomes the start state's E_0, so the
  /// first step of the episode pays λ(E_0 − γE_1) like every other step (with an unknown E_0 the
  /// first step paid nothing, and a policy learnt to raise E_1 at no cost: docs/trainer.md).
  virtual void reset_env(int env, const StepResult& start) = 0;
  /// Whether env's episode gets the walking aids (env.walking_starts; called after reset_env at each
  /// episode start). A stage without walking aids may ignore it.
  virtual void set_walking(int /*env*/, bool /*on*/) {}
  /// Optional internal state (per-env previous energies) for resume.
  [[nodiscard]] virtual std::string save_state() const { return {}; }
  virtual void load_state(const std::string& /*state*/) {}
};

}  // namespace trainer
