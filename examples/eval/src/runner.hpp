// runner.hpp (eval-internal) — trial batches on the G1 VecEnv: job lists, the per-step metric
// samples (library TrialTracker), and the per-step series behind Fig. 6.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/eval.hpp"
#include "g1sim/g1sim.hpp"
#include "policy.hpp"
#include "unirelo/metrics.hpp"

namespace unirelo::eval {

/// One trial: where, from which template, with which reset seed.
struct TrialJob {
  int terrain_i = 0;        ///< index into EvalOptions::terrains.
  int posture_i = 0;        ///< index into EvalOptions::postures.
  int seed_i = 0;           ///< 0 .. seeds-1.
  int trial = 0;            ///< 0 .. trials-1.
  unirelo::Terrain terrain = unirelo::Terrain::kFlat;
  int template_index = -1;  ///< -1 = standing default pose.
  std::uint64_t reset_seed = 0;
};

struct TrialOutcome {
  TrialJob job;
  unirelo::TrialResult<double> result;
  bool blew_up = false;     ///< the sim reset this env after a blow-up: trial ended there.
};

/// Per-step signals derived with the library pipeline (unirelo::evaluate_with_potential, default
/// PipelineParams): signed support margin (Eq. 6, foot corners only) and recovery progress α (Eq. 10).
struct LibStep {
  double margin = 0;
  double alpha = 0;
};
[[nodiscard]] LibStep lib_step(const unirelo::StepSignals<double>& s);

/// The metric sample of one control step (heading-frame velocities, margin, h, o, command).
[[nodiscard]] unirelo::TrialSample<double> trial_sample(const g1sim::EnvSignals& sig, double margin);

/// Mean ± spread accumulators of the Fig. 6 series per terrain (one slot per control step).
struct SeriesAccumulator {
  int steps = 0;
  std::vector<std::vector<int>> count;                  ///< [terrain][step] samples (blown-up envs drop out)
  std::vector<std::vector<double>> sum_alpha, sq_alpha, sum_tilt, sq_tilt, sum_sigma, sq_sigma;  ///< [terrain][step]
  void init(int num_terrains, int num_steps);
};

/// Region of interest (foot-contact region) for σ_h and the heat maps, in the heading directions.
struct Roi {
  double length = 0.8;   ///< along the forward direction [m].
  double width = 0.5;    ///< lateral [m].
};

/// Std of terrain heights on a grid (spacing `spacing`) over the ROI centred at (cx, cy), forward
/// axis at yaw `yaw` (population std, metres).
[[nodiscard]] double local_height_std(const g1sim::VecEnv& env, int e, double cx, double cy, double yaw,
                                      const Roi& roi, double spacing);

/// Builds the sim config of a run (DR switches, horizon, threads, model/template paths) with the
/// gait clock `clock` (the policy's, Policy::gait_clock(); off by default).
[[nodiscard]] g1sim::SimConfig sim_config(const EvalOptions& o, int num_envs, const g1sim::GaitClock& clock = {});

/// Parses the terrain / posture keys. @throws std::invalid_argument for unknown keys.
[[nodiscard]] unirelo::Terrain parse_terrain(const std::string& key);
/// "prone" / "supine" / "side" → 0/1/2, "standing" → -1.
[[nodiscard]] int parse_posture(const std::string& key);

/// The full job list: terrains × postures × seeds × trials, templates chosen deterministically
/// (templates of the posture made on the same terrain if any, else of the posture on any terrain).
/// @throws std::invalid_argument if a posture has no template.
[[nodiscard]] std::vector<TrialJob> make_jobs(const EvalOptions& o, const g1sim::TemplateSet& templates);
/// One job of that list (o.terrains[terrain_i], o.postures[posture_i], seed seed_i, trial `trial`),
/// made without the list: the same template and reset seed whatever o.seeds and o.trials are.
/// @throws std::invalid_argument as make_jobs, or for an index out of range.
[[nodiscard]] TrialJob make_job(const EvalOptions& o, const g1sim::TemplateSet& templates, int terrain_i,
                                int posture_i, int seed_i, int trial);
/// The reset of a trial: its terrain, template, command and reset seed, as a standalone episode
/// (ResetSpec::standalone), so the trial runs the same in any batch and in `unirelo rollout`.
[[nodiscard]] g1sim::ResetSpec trial_reset_spec(const TrialJob& job, const Eigen::Vector3d& command);
/// The policy's actions for n envs, one env at a time: a batched matrix product may round
/// differently for other batch sizes, and an env's actions must not depend on its batch. `obs_dim`
/// is the env's column height (VecEnv::obs_dim()). @throws std::invalid_argument if it is not the
/// policy's (an env built without the policy's gait clock).
void act_per_env(Policy& policy, const float* obs, int obs_dim, int n, float* actions);

/// Per-step observer of run_trials (the rollout recorder is one). Called from the stepping thread.
class TrialObserver {
 public:
  virtual ~TrialObserver() = default;
  /// After the reset of jobs[job] (step 0) and after each control step (step k + 1) while the trial
  /// is live (not after a blow-up); `e` is the trial's env in `env`.
  virtual void on_step(std::size_t job, int step, const g1sim::VecEnv& env, int e) = 0;
  /// Once per trial, when its batch has run to the horizon.
  virtual void on_trial_end(std::size_t job, const TrialOutcome& outcome) = 0;
};

/// Runs `jobs` under `policy` in batches of ≤ o.batch_envs envs (a fresh VecEnv per call so the
/// numbers do not depend on what ran before). `command_protocol` selects u = [forward_cmd, 0, 0]
/// (Protocol B) instead of zero. If `series` is non-null it accumulates the Fig. 6 statistics.
[[nodiscard]] std::vector<TrialOutcome> run_trials(Policy& policy, bool command_protocol,
                                                   const std::vector<TrialJob>& jobs, const EvalOptions& o,
                                                   SeriesAccumulator* series, int* blowups = nullptr,
                                                   TrialObserver* observer = nullptr);

/// splitmix64-style mixing of a few integers into one seed.
[[nodiscard]] std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0, std::uint64_t d = 0);

}  // namespace unirelo::eval
