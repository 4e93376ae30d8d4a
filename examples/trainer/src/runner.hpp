// runner.hpp — the trainer's runner state (internal): the env, reward stage and reference source,
// the actor-critic and its PPO update, the AMP learner, the start policy and the assist schedule,
// per-env episode state and the log. trainer.cpp holds the loop (rollout → rewards → update → log),
// episodes.cpp the episode bookkeeping, log_row.cpp the log's columns, sync.cpp the data-parallel
// merges, trainer_io.cpp the checkpoint sections and the exported policy bytes.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "amp.hpp"
#include "assist.hpp"
#include "episode_log.hpp"
#include "episodes.hpp"
#include "log_row.hpp"
#include "modules.hpp"
#include "ppo.hpp"
#include "rollout_storage.hpp"
#include "start_policy.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/comm.hpp"
#include "trainer/trainer.hpp"
#include "unirelo/metrics.hpp"

namespace trainer {

struct Trainer::Impl {
  TrainConfig cfg;
  std::unique_ptr<TrainEnv> env;
  std::unique_ptr<ReferenceSource> refs;
  std::unique_ptr<RewardStage> reward;
  int num_envs = 0, obs_dim = 0, critic_dim = 0, action_dim = 0, amp_dim = 0, steps_per_env = 0;
  bool privileged = false;  ///< the critic reads the env's critic observation group
  unirelo::GateMode mode = unirelo::GateMode::kContinuous;
  std::vector<std::string> terms;
  int max_episode_steps = 500;
  double rho = 1.0;

  ActorCritic ac{nullptr};
  std::unique_ptr<PpoUpdate> ppo;
  std::unique_ptr<AmpLearner> amp;
  std::unique_ptr<StartPolicy> starts;
  AssistSchedule assist;
  RunningNorm obs_norm, critic_norm;
  Rng rng{1};
  RolloutStorage storage;

  std::vector<Episode> episodes;
  std::vector<unirelo::TrialTracker<double>> tracker;
  EpisodeLog log;
  int iter = 0;
  std::int64_t steps = 0;
  ScheduleClock schedule_clock;  ///< the recipe's gates (config.hpp); checkpointed as 'schedule_clock'
  double wall = 0;
  long blowups_seen = 0;
  long nonfinite = 0;
  Timing timing;
  std::vector<std::string> columns;
  StepObserver observer;
  double sim_seconds = 0;  ///< time inside env->step, summed

  // data parallel (set_comm): null/false = the serial trainer
  Comm* comm = nullptr;
  bool dp = false;
  int rank = 0, ranks = 1;
  long nonfinite_logged = 0;  ///< the job-wide count of the last log row (what rank 0 saves)
  long blowups_logged = 0;
  RunningNorm pending_obs, pending_critic;       ///< this iteration's samples, not yet merged
  std::vector<EpisodeOutcome> pending_outcomes;  ///< this iteration's outcomes, not yet merged
  std::atomic<std::uint64_t> gradient_collectives{0};  ///< gradient all-reduces so far (both channels)

  // one control step's scratch (act_and_step)
  std::vector<float> obs_buf, critic_buf, act_buf, mu_buf, val_buf, logp_buf, phi_buf;
  std::vector<float> env_act_buf;  ///< act_buf plus env.gait_feedforward's leg offsets (training only)
  std::vector<double> rew_buf, alpha_buf;
  std::vector<std::uint8_t> bad_buf;
  std::vector<Wrench> wrench_buf;

  void warn(const std::string& what);
  void init();
  /// Normalized actor (and critic) inputs of every env into obs_buf / critic_buf; an env whose
  /// observation is not finite is restarted first.
  void observe(bool update_norm);
  /// observe → act → env step → rewards (stage 1, AMP frames, Φ, style) for every env. training:
  /// sampled actions, values and log-probs, assist wrenches; otherwise the mean (+ noise if given).
  void act_and_step(bool training, Rng* noise, int step_index);
  /// One iteration: rollout → rewards → update → log; returns the log row (columns: `columns`).
  std::vector<double> iterate();
  EvalSummary evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic);

  // trainer.cpp: the rollout's rooms
  /// The step's inputs, actions, log-probs, values and scaled rewards into rollout row `off`.
  void store_step(std::size_t off);
  const float* add_gait_feedforward();
  void store_reference(int step_index);
  /// The step's rewards, α, gates and logging terms into `sums`; α into the AMP learner's record.
  void record_rewards(RolloutSums& sums);
  /// The two updates' figures (PpoUpdate::update, AmpLearner::update) and their wall seconds.
  struct UpdateStats {
    std::vector<double> ppo;
    DiscStats disc{};
    double t_ppo = 0, t_disc = 0;
  };
  /// The update: last values, GAE, then the PPO and discriminator updates side by side.
  UpdateStats update();

  // episodes.cpp
  void start_episode(int e, const EpisodeStart& s);
  void restart(int e) { start_episode(e, starts->draw(rng, rng.next())); }
  /// Adds the step to every env's episode and sets rollout row `off`'s done flags: a blow-up, a
  /// non-finite step, a time-out (or standing-fall cut) and a fall termination end an episode.
  /// Returns the envs whose episode ended by time-out (bootstrapped).
  std::vector<int> advance_episodes(std::size_t off);
  /// Time-out bootstrap: rewards of `timed_out` in row `off` += γ V(post-step observation).
  void bootstrap_timeouts(const std::vector<int>& timed_out, std::size_t off);
  /// Every env done in row `off`: its outcome (unless it blew up) to the learning state (serial)
  /// or to pending_outcomes (data parallel), then a new episode.
  void finish_episodes(std::size_t off, RolloutSums& sums);
  [[nodiscard]] EpisodeOutcome outcome_of(int e) const;
  /// Tells the learning state about one finished episode (sampler, curricula, log).
  void apply_outcome(const EpisodeOutcome& o, RolloutSums& sums);

  // log_row.cpp
  /// The one list of log columns: puts every (name, value) of the row of figures `f`.
  void fill_row(LogRow& row, const RowFigures& f) const;
  void build_columns();
  [[nodiscard]] std::vector<double> log_row(const RowFigures& f) const;

  // sync.cpp (data parallel only)
  /// Merges every rank's pending normalizer moments into the normalizers (one all-reduce).
  void merge_norms();
  /// Every rank's outcomes, in rank order (one gather).
  std::vector<EpisodeOutcome> merge_outcomes(const std::vector<EpisodeOutcome>& mine);
  /// End of the rollout: merge_norms, then every rank's pending outcomes applied in rank order.
  void sync_rollout(RolloutSums& sums);
  /// The log row's per-rank figures summed/averaged over ranks, in place (one all-reduce).
  void merge_row_figures(RowFigures& f);
  /// This rank's per-process sections (kLocalSections) as one blob, for rank 0's checkpoint.
  [[nodiscard]] std::string local_sections() const;
  /// Rank 0's checkpoint: every other rank's local_sections() of this iteration as "rank<r>".
  void add_peer_sections(Sections& s) const;
  /// The checkpoint as this rank loads it: a rank > 0 of the writer's rank count and envs per
  /// rank sees its own "rank<r>" sections in place of rank 0's (and sets own_local).
  [[nodiscard]] Sections own_view(Sections s, const std::string& path);
  std::vector<std::string> peer_sections;  ///< rank 0: every rank's local_sections() (verify_ranks_agree)
  int peer_sections_iter = -1;              ///< the iteration peer_sections were gathered at
  bool own_local = false;                   ///< this rank's own per-process sections were loaded

  // trainer_io.cpp
  [[nodiscard]] std::string policy_bytes() const;
  [[nodiscard]] Sections make_sections() const;
  void load_sections(const Sections& s, const std::string& path);
  /// @throws std::runtime_error naming the file and section if a loaded network holds NaN or inf.
  void refuse_nonfinite_networks(const std::string& path) const;
  int saved_terrains = 0;  ///< terrain count of the checkpoint being loaded (load_sections)
  [[nodiscard]] std::string state_bytes() const;
  /// `saved_envs`: how many episodes the section holds (the writer's envs per process).
  void load_state_bytes(const std::string& bytes, const std::string& path, bool restore_episodes, int saved_envs);
  /// Hash of the state every rank must hold identically (networks, normalizer, lr, sampler,
  /// curricula, log, counters).
  [[nodiscard]] std::uint64_t learning_state_hash() const;
};

}  // namespace trainer
