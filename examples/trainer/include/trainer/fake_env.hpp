// trainer/fake_env.hpp — small deterministic stand-ins for the simulator, the reference motions and
// the reward pipeline: used by the trainer's tests (resume bit-identity, NaN guards, learning signal)
// and as the `fake` backend. The fake env's state is serializable, so resume is exact with it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "trainer/env.hpp"
#include "trainer/rl_core.hpp"

namespace trainer {

/// A linear "robot" with S = action_dim joints: x' = 0.8 x + 0.2 a + 0.01 ε (ε per-env seeded).
/// Observation [x, a_prev, u]; h = 0.1 + 0.8 σ(mean x), o = tanh(mean x): pushing x up "stands up".
class FakeEnv final : public TrainEnv {
 public:
  FakeEnv(int num_envs, int action_dim, std::uint64_t seed);
  int num_envs() const override { return n_; }
  int obs_dim() const override { return 2 * a_ + 3; }
  int action_dim() const override { return a_; }
  int amp_dim() const override { return a_; }
  int num_templates() const override { return 3; }
  double control_dt() const override { return 0.02; }
  /// A start clip k (ResetRequest::clip) starts at x = −1 + phase (phase 1: already "up").
  int num_start_clips() const override { return 2; }
  std::string start_clip_name(int k) const override { return "fake_clip" + std::to_string(k); }
  std::string template_posture(int j) const override { return j == 0 ? "prone" : (j == 1 ? "supine" : "side"); }
  const StepResult& reset(int env, const ResetRequest& request) override;
  /// An assist wrench lifts the state: x += 0.002 · F_z per step (so assist curricula can be tested).
  const StepResult& step(const float* actions, const Wrench* assist = nullptr) override;
  const StepResult& result() const override { return result_; }
  RobotState state(int env) const override;
  long total_blowups() const override { return blowups_; }
  std::string policy_metadata_json() const override;
  bool save_state(std::string* out) const override;
  bool load_state(const std::string& in) override;

  /// Test hooks: the next observation of env is NaN / the next step of env blows up.
  void poison_observation(int env) { poison_obs_ = env; }
  void poison_blowup(int env) { poison_blow_ = env; }
  int reset_count() const { return resets_; }

 private:
  void refresh(int env);
  void amp_frame(int env, float* z) const;
  int n_, a_;
  StepResult result_;
  std::vector<float> amp_;
  std::uint64_t seed_;
  std::vector<double> x_, prev_, act_, zeros_, lo_, hi_;
  std::vector<double> cmd_;
  std::vector<float> obs_;
  std::vector<unirelo::StepSignals<double>> sig_;
  std::vector<Rng> rng_;
  std::vector<std::uint8_t> blew_;
  long blowups_ = 0;
  int resets_ = 0;
  int poison_obs_ = -1, poison_blow_ = -1;
};

/// Reference windows: an AR(1) process around +0.5 per joint (a "standing" style).
class FakeReference final : public ReferenceSource {
 public:
  explicit FakeReference(int dim) : dim_(dim) {}
  int amp_dim() const override { return dim_; }
  void sample(int horizon, int count, std::uint64_t seed, float* out) override;

 private:
  int dim_;
};

/// Minimal stand-in for the library pipeline: α = clip((h − 0.1)/0.8), task = h + o,
/// style = ρ Σ g_i r(Φ_i) via the library's gates/branch rewards, reg = 0.01 |a|².
class FakeReward final : public RewardStage {
 public:
  FakeReward(int num_envs, double rho, int gate_mode);
  std::vector<std::string> term_names() const override { return {"task", "style", "reg"}; }
  void evaluate(const StepResult& step) override;
  double alpha(int env) const override { return alpha_[static_cast<std::size_t>(env)]; }
  void apply_style(const float* phi) override;
  double total(int env) const override { return total_[static_cast<std::size_t>(env)]; }
  double term(int env, int i) const override { return terms_[static_cast<std::size_t>(3 * env + i)]; }
  void reset_env(int, const StepResult&) override {}

 private:
  int n_;
  double rho_;
  int mode_;
  std::vector<double> alpha_, total_, terms_;
};

}  // namespace trainer
