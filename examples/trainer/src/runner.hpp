// runner.hpp — the trainer's runner state (internal): the env, reward stage and reference source,
// the actor-critic and its PPO update, the AMP learner, the start policy and the assist schedule,
// per-env episode state and the log. trainer.cpp holds the loop (rollout → rewards → update → log),
// trainer_io.cpp the checkpoint sections and the exported policy bytes.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "amp.hpp"
#include "assist.hpp"
#include "episode_log.hpp"
#include "modules.hpp"
#include "ppo.hpp"
#include "rollout_storage.hpp"
#include "start_policy.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/comm.hpp"
#include "trainer/trainer.hpp"
#include "unirelo/metrics.hpp"

namespace trainer {

/// A finished (not blown-up) episode as the shared learning state sees it: what the TPP sampler,
/// the clip curriculum, the assist schedule and the episode log are told. Data-parallel ranks
/// exchange these every control step and apply all of them in rank order.
struct EpisodeOutcome {
  EpisodeStart start;
  bool stood = false, kept_up = false;
  double ret = 0;
  int len = 0;
  double upright_s = 0;  ///< standing starts: seconds before the first fall
};

/// Per-env state of the running episode.
struct Episode {
  EpisodeStart start;
  double ret = 0;
  int len = 0;
  std::vector<double> ho;  ///< (h, o) per step (replayed into the tracker on resume)
};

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

  // one control step's scratch (act_and_step)
  std::vector<float> obs_buf, critic_buf, act_buf, mu_buf, val_buf, logp_buf, phi_buf;
  std::vector<double> rew_buf, alpha_buf;
  std::vector<std::uint8_t> bad_buf;
  std::vector<Wrench> wrench_buf;

  void warn(const std::string& what);
  void init();
  void build_columns();
  void start_episode(int e, const EpisodeStart& s);
  void restart(int e) { start_episode(e, starts->draw(rng, rng.next())); }
  /// Normalized actor (and critic) inputs of every env into obs_buf / critic_buf; an env whose
  /// observation is not finite is restarted first.
  void observe(bool update_norm);
  /// observe → act → env step → rewards (stage 1, AMP frames, Φ, style) for every env. training:
  /// sampled actions, values and log-probs, assist wrenches; otherwise the mean (+ noise if given).
  void act_and_step(bool training, Rng* noise, int step_index);
  /// Data parallel: merges every rank's observation batch into the normalizers (one all-reduce).
  void update_norms_merged();
  /// Tells the learning state about one finished episode (sampler, curricula, log).
  void apply_outcome(const EpisodeOutcome& o, int& finished, double& finished_success);
  /// Data parallel: every rank's outcomes of this step, in rank order.
  std::vector<EpisodeOutcome> merge_outcomes(const std::vector<EpisodeOutcome>& mine);
  /// Data parallel: the log row's per-rank figures summed/averaged over ranks (in place).
  void merge_row_sums(std::vector<double>& sums);
  std::vector<double> iterate();
  EvalSummary evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic);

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
