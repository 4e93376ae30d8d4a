// trainer/env.hpp — what the trainer needs from a simulator, a reference-motion source and a reward
// stage. The real implementations wrap g1sim (examples/sim), the motion part (examples/motion) and
// the library's reward pipeline; tests and benchmarks use small fakes with the same interfaces.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "unirelo/core.hpp"
#include "unirelo/state.hpp"

namespace trainer {


/// How to start one episode.
struct ResetRequest {
  unirelo::Terrain terrain = unirelo::Terrain::kFlat;
  int template_index = 0;                  ///< fallen-pose template j (−1 = standing pose).
  std::array<double, 3> command{0, 0, 0};  ///< u = [v_x, v_y, ω_z] in the heading frame H.
  std::uint64_t seed = 0;
};

/// A batch of N environments stepped together at the control rate.
class TrainEnv {
 public:
  virtual ~TrainEnv() = default;
  [[nodiscard]] virtual int num_envs() const = 0;
  [[nodiscard]] virtual int obs_dim() const = 0;
  [[nodiscard]] virtual int action_dim() const = 0;
  [[nodiscard]] virtual int amp_dim() const = 0;      ///< D of one AMP frame z.
  [[nodiscard]] virtual int num_templates() const = 0;
  [[nodiscard]] virtual double control_dt() const = 0;
  virtual void reset(int env, const ResetRequest& request) = 0;
  /// actions: action_dim × N column-major (env-contiguous).
  virtual void step(const float* actions) = 0;
  /// obs_dim × N column-major float (env-contiguous).
  [[nodiscard]] virtual const float* observations() const = 0;
  [[nodiscard]] virtual const unirelo::StepSignals<double>& signals(int env) const = 0;
  /// Writes env's current AMP frame z (amp_dim floats).
  virtual void amp_frame(int env, float* z) const = 0;
  /// Whether env blew up (and was reset by the simulator) during the last step.
  [[nodiscard]] virtual bool blew_up(int env) const = 0;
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
  virtual void evaluate(const TrainEnv& env) = 0;
  [[nodiscard]] virtual double alpha(int env) const = 0;
  /// phi: 3 values per env, env-major (phi[3e + i], i = frame, seq, gait; unused slots 0).
  virtual void apply_style(const float* phi) = 0;
  [[nodiscard]] virtual double total(int env) const = 0;
  [[nodiscard]] virtual double term(int env, int index) const = 0;
  /// Episode boundary of env (e.g. the potential term's previous energy is forgotten).
  virtual void reset_env(int env, const TrainEnv& source) = 0;
  /// Optional internal state (per-env previous energies) for resume.
  [[nodiscard]] virtual std::string save_state() const { return {}; }
  virtual void load_state(const std::string& /*state*/) {}
};

}  // namespace trainer
