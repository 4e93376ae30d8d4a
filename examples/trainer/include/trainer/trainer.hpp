// trainer/trainer.hpp — the PPO + three gated AMP discriminators learner (Sec. III-B, Eq. (1)-(5)),
// with TPP episode initialization (Sec. III-D). Torch lives behind a pimpl: this header is torch-free.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "trainer/amp_separation.hpp"
#include "trainer/config.hpp"
#include "trainer/env.hpp"

namespace trainer {

class Comm;

/// Deterministic-policy evaluation (mean action, no learning, no normalizer update).
struct EvalSummary {
  int episodes = 0;
  double mean_return = 0;       ///< mean undiscounted episode return.
  double mean_step_reward = 0;  ///< mean per-step reward.
  double mean_return_without_style = 0;  ///< mean episode return minus ρ·M_style (task + TCG − reg).
  double mean_alpha = 0;        ///< mean recovery progress α over all steps.
  double success_rate = 0;      ///< fraction of episodes reaching the stable-upright condition.
  int standing_episodes = 0;    ///< episodes that started standing (EnvConfig::standing_fraction).
  /// Mean seconds those stayed up before the first fall (UprightCondition fall rule: h < 0.40 m
  /// or o < 0.5); the full episode if never; NaN when there were none.
  double standing_upright_s = 0;
  /// Per start label ("standing", "prone", "supine", "side"): {episodes, successes}.
  std::map<std::string, std::pair<int, int>> by_start;
  /// Success rate over the episodes that started fallen (NaN when there were none).
  double fallen_success_rate = 0;
};

/// What an observer sees after every control step of training or evaluation.
struct StepView {
  bool training = true;
  int step = 0;                        ///< control step within the rollout (training) or episode (evaluation)
  const StepResult* result = nullptr;  ///< the env's batched result after the step
  const float* actions = nullptr;      ///< action_dim × N, the policy's actions (without env.gait_feedforward)
  const Wrench* assist = nullptr;      ///< the assist wrenches applied (null: none)
  const double* reward = nullptr;      ///< N total rewards (non-finite → 0)
  const double* alpha = nullptr;       ///< N recovery progress values
  const RewardStage* rewards = nullptr;  ///< per-term breakdown of this step
};
using StepObserver = std::function<void(const StepView&)>;

/// Called with every gradient of one network flattened into one buffer, between backward() and the
/// clip/optimizer step (data-parallel training averages them here). Null = identity.
using GradientHook = std::function<void(float* data, std::size_t count)>;

class Trainer {
 public:
  /// Takes ownership of the three collaborators. @throws std::invalid_argument on dimension
  /// mismatches (env vs reference AMP dimension, ...).
  Trainer(const TrainConfig& config, std::unique_ptr<TrainEnv> env, std::unique_ptr<ReferenceSource> refs,
          std::unique_ptr<RewardStage> reward);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  [[nodiscard]] const TrainConfig& config() const;
  [[nodiscard]] int iteration() const;        ///< completed iterations.
  [[nodiscard]] std::int64_t env_steps() const;
  /// The recipe's clock (its gates' wait; config.hpp ScheduleClock), saved in the checkpoint.
  [[nodiscard]] const ScheduleClock& schedule_clock() const;
  void set_schedule_clock(const ScheduleClock& clock);
  [[nodiscard]] TrainEnv& env();

  /// CSV header (column names) and one row per run_iteration().
  [[nodiscard]] const std::vector<std::string>& log_columns() const;
  /// Rollout of run.steps_per_env steps, PPO update, discriminator updates. Returns the log row.
  std::vector<double> run_iteration();

  /// Time split of the last iteration [s]: simulation, inference (actor/critic/discriminator
  /// forward + reward pipeline), PPO update, discriminator update.
  struct Timing { double sim = 0, inference = 0, ppo = 0, disc = 0, total = 0; };
  [[nodiscard]] Timing last_timing() const;

  /// Atomic checkpoint (temp file in the same directory, fsync, rename). A failure leaves any
  /// previous file at `path` untouched. @throws std::runtime_error naming the file.
  void save_checkpoint(const std::string& path) const;
  /// Restores everything written by save_checkpoint. @throws std::runtime_error naming the file and
  /// what is wrong (truncated, checksum, version, which dimension mismatched).
  void load_checkpoint(const std::string& path);

  /// Runs `episodes_per_env` full episodes per env with the mean action (or, if `stochastic`, with
  /// actions sampled from the Gaussian policy using a noise stream derived from `seed` only). Resets every env before
  /// and after (training afterwards starts fresh episodes). Seeds come from `seed` only, so two
  /// calls with the same seed evaluate the same initial states.
  EvalSummary evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic = false);

  /// The policy alone (actor-critic weights + observation normalizer), to evaluate another policy
  /// under the same (current) discriminators and reward, e.g. untrained vs trained.
  [[nodiscard]] std::string policy_snapshot() const;
  /// @throws std::runtime_error if the snapshot does not fit this trainer's networks.
  void restore_policy(const std::string& snapshot);

  /// Mean action for one raw (unnormalized) observation (what the exported module computes).
  [[nodiscard]] std::vector<float> act_deterministic(const std::vector<float>& raw_obs) const;

  /// All learnable parameters and optimizer-independent state concatenated (tests compare these).
  [[nodiscard]] std::vector<float> flat_parameters() const;
  /// Number of warnings issued for non-finite values (observations, rewards, losses).
  [[nodiscard]] long nonfinite_events() const;

  /// Which AMP features tell the reference from this process's replayed policy windows, per branch
  /// ("frame", "seq", "gait"; unused branches are left out), on `count` windows per side drawn with
  /// a generator of its own seeded by the iteration (the training stream is untouched).
  struct BranchSeparation {
    std::string branch;
    std::vector<FeatureSeparation> features;  ///< largest separation first
  };
  [[nodiscard]] std::vector<BranchSeparation> amp_separation(int count) const;

  /// Observer called after every control step (recorders, viewers); null removes it.
  void set_observer(StepObserver observer);
  /// Gradient reducer for the actor-critic and the discriminators (see GradientHook).
  void set_gradient_reducer(GradientHook hook);
  /// Data-parallel training over `comm`'s ranks (trainer/comm.hpp; not owned, must outlive the
  /// trainer). Each rank's env holds its share of the envs and its own seed (see make_trainer); this
  /// installs the gradient averaging (PPO's KL rides in the same all-reduce), gives ranks > 0 their
  /// own episode stream, and from now on merges normalizer moments, episode outcomes and log figures
  /// once per iteration, at the end of the rollout (docs/scaling.md), so every rank holds the same
  /// learning state. Call once, right after construction (before load_checkpoint). Null or a
  /// one-rank comm: no-op (the serial trainer, bit for bit).
  void set_comm(Comm* comm);
  /// Data parallel: the gradient all-reduces made so far (both channels; the rest of
  /// Comm::stats' calls are the once-per-iteration merges and checks). Serial: 0.
  [[nodiscard]] std::uint64_t gradient_collectives() const;
  /// Data parallel: compares a hash of the learning state across ranks (a collective). @throws
  /// CollectiveError on every rank if any rank differs from rank 0. Serial: no-op.
  void verify_ranks_agree();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Reads the config stored in a checkpoint (for `resume`). @throws std::runtime_error.
[[nodiscard]] TrainConfig checkpoint_config(const std::string& path);
/// Where a lean checkpoint (run.checkpoint_replay: false) keeps its optimizer state:
/// "<dir>/checkpoint.bin" → "<dir>/checkpoint.optimizer.bin". Resume uses it when it belongs to the
/// same save; without it the Adam moments start from zero (with a note).
[[nodiscard]] std::string optimizer_file_path(const std::string& checkpoint_path);

/// Writes the actor (observation normalization folded in) as TorchScript `<dir>/policy.pt` and the
/// sidecar `<dir>/policy.json`. @throws std::runtime_error naming the file.
void export_policy(const std::string& checkpoint_path, const std::string& out_dir);

/// Runs the exported module on one observation vector (for tests and the evaluator).
[[nodiscard]] std::vector<float> run_exported_policy(const std::string& pt_path, const std::vector<float>& obs);

}  // namespace trainer
