// amp.hpp — the three gated least-squares AMP discriminators (Eq. 3–5): their networks and Adam
// optimizers, the AMP frame normalizer (fitted once on reference frames), each env's window history,
// the replay buffer of policy windows with their α, Φ_i on the current windows, and the
// discriminator update with the gradient penalty. Objective values and dL/dΦ come from the library
// (unirelo/amp.hpp); torch only back-propagates them.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "trainer/amp_separation.hpp"
#include "modules.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/env.hpp"
#include "trainer/rl_core.hpp"
#include "unirelo/amp.hpp"
#include "unirelo/gates.hpp"

namespace trainer {

/// Longest window any branch reads (the gait branch); replay stores windows of this length.
inline constexpr int kMaxHorizon = 10;
/// Per branch, update() reports {mean Φ_ref, mean Φ_pol, loss, gp, gate-weighted mean Φ_pol}.
inline constexpr int kDiscStats = 5;
using DiscStats = std::array<double, 3 * kDiscStats>;

class AmpLearner {
 public:
  /// Creates the discriminators of the branches `mode` uses (draws their initial weights from the
  /// global torch generator, so construct after the actor-critic).
  AmpLearner(int num_envs, int amp_dim, unirelo::GateMode mode, const AmpConfig& cfg, double gp_weight);

  [[nodiscard]] int horizon(int i) const { return horizon_[static_cast<std::size_t>(i)]; }
  /// Fits the AMP normalizer on 4096 reference frames drawn with `seed` (fixed afterwards).
  void fit_normalizer(ReferenceSource& refs, std::uint64_t seed);

  /// amp.policy_joint_vel = difference: the policy frames' joint velocities (n values at
  /// qd_offset) become (q_t − q_{t−1}) / dt of the joint positions at q_offset, the convention of
  /// the reference clips. Call before the first reset_env.
  void use_difference_velocity(int q_offset, int qd_offset, int n, double dt);
  /// amp.masked_joints: the features at `indices` read 0 on both sides from now on (policy frames,
  /// reference samples, the normalizer's fit). Call before fit_normalizer and the first reset_env.
  /// @throws std::invalid_argument on an index outside [0, D).
  void mask_features(std::vector<int> indices);
  /// env's current 10-frame window, oldest frame first, raw (tests inspect it).
  [[nodiscard]] std::vector<float> window(int env) const {
    const auto w = history_->window(env, kMaxHorizon);
    return std::vector<float>(w.data(), w.data() + w.size());
  }
  /// The normalizer the discriminators read (tests inspect it).
  [[nodiscard]] const RunningNorm& normalizer() const { return norm_; }

  /// Episode start of env: its window history becomes the frame repeated (non-finite → zeros).
  void reset_env(int env, const float* frame);
  /// Appends every env's current AMP frame of `step` to its history (non-finite → zeros).
  void push_frames(const StepResult& step);
  /// Φ_i on every env's current window (no grad): phi is env-major, 3 per env, unused slots 0.
  void discriminate(std::vector<float>& phi);
  /// Stores env's 10-frame policy window and its α in the replay buffer.
  void record(int env, double alpha);

  /// cfg.updates steps per branch: reference windows (unweighted) vs replayed policy windows
  /// weighted by the library's gated_policy_weights (Eq. 5), plus the gradient penalty on the
  /// reference inputs. Uses only its own generator (seeded by `seed`), the replay buffer, `refs`
  /// and the discriminators, so it may run concurrently with the PPO update. Returns per branch
  /// {mean Φ_ref, mean Φ_pol, loss, gp, Σ w Φ_pol / Σ w} (NaN for unused branches; the last is the
  /// mean over the policy windows the branch's gate g_i(α) = w puts weight on, NaN when Σ w = 0);
  /// `skipped` counts non-finite steps.
  DiscStats update(ReferenceSource& refs, std::uint64_t seed, int& skipped);

  /// Per used branch i (others empty): feature_separation() of `count` reference windows against
  /// `count` replayed policy windows weighted by the gate g_i(α), on the raw frames. Its own
  /// generator (seeded by `seed`); reads the replay and `refs` only, so training is unchanged.
  /// Empty vectors while the replay is empty.
  [[nodiscard]] std::array<std::vector<FeatureSeparation>, 3> separation(ReferenceSource& refs, std::uint64_t seed,
                                                                         int count) const;

  /// `collective`: data-parallel mode, where every rank must take part in every step's all-reduce:
  /// a rank whose loss is not finite sends NaN gradients, and a non-finite reduced gradient makes
  /// every rank skip the step.
  void set_gradient_reducer(GradientReducer r, bool collective = false) {
    reduce_ = std::move(r);
    collective_ = collective;
  }

  /// Data parallel over `ranks` ranks: amp.batch and amp.replay_capacity count the whole job, so each
  /// rank draws batch / ranks windows per step from a replay of capacity / ranks (at least 1): the
  /// averaged gradient is that of one batch of amp.batch windows, as in one process. Call before
  /// the first record().
  void share_over(int ranks);

  /// Checkpoint sections: disc<i>, disc_optimizer<i>, amp_norm, amp_history and, when
  /// `with_replay`, replay (a lean checkpoint refills it from new rollouts after resume).
  void save(Sections& s, bool with_replay) const;
  /// `with_history`: restore each env's window history (false when the checkpoint was written with
  /// another number of envs per process; restarted envs begin new histories). A replay section of
  /// another capacity (written by another rank count) is skipped: the replay refills, as after a
  /// lean checkpoint.
  /// @throws std::runtime_error naming `path` and the section on any mismatch.
  void load(const Sections& s, const std::string& path, bool with_history = true);

  /// Parameters of the used discriminators, flattened (tests compare these).
  void append_parameters(std::vector<float>& out) const;

 private:
  int N_, D_;
  unirelo::GateMode mode_;
  AmpConfig cfg_;
  double w_gp_;
  std::array<int, 3> horizon_{0, 0, 0};
  std::array<Mlp, 3> disc_{Mlp(nullptr), Mlp(nullptr), Mlp(nullptr)};
  std::array<std::unique_ptr<torch::optim::Adam>, 3> opt_;
  RunningNorm norm_;
  ReplayBuffer replay_;
  std::unique_ptr<unirelo::AmpHistory<float>> history_;
  std::vector<float> frame_, window_;
  /// Policy-side difference velocities: joint slice and each env's previous joint positions.
  int fd_q_ = -1, fd_qd_ = -1, fd_n_ = 0;
  double fd_dt_ = 0;
  std::vector<float> prev_q_;
  std::vector<int> masked_;
  /// Zeroes the masked features of `frames` consecutive frames at x.
  void apply_mask(float* x, int frames) const;
  /// `count` reference windows of H frames (masked) and `count` replayed policy windows (their last
  /// H frames) with their α, drawn from `rng` in that order (one draw for the references, then the
  /// replay indices).
  void draw_windows(ReferenceSource& refs, Rng& rng, int H, int count, std::vector<float>& ref, std::vector<float>& pol,
                    std::vector<float>& alpha, std::vector<int>& idx) const;
  void difference_velocity(int env);
  int ranks_ = 1;
  /// amp.norm = joint: folds a batch of n raw frames into the normalizer (merged over ranks).
  void update_norm(const float* x, int n);
  GradientReducer reduce_;
  bool collective_ = false;
};

}  // namespace trainer
