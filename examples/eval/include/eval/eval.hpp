// eval/eval.hpp — the evaluator of the paper's two simulation protocols (Sec. IV-A zero-command
// get-up-to-stand → Table II; Sec. IV-C continuous-command recovery-to-tracking → Table III, Eq. 15)
// and the CSV dumps behind Figs. 3, 5, 6, 7 and 9 (plotted by scripts/plot_eval.py).
//
// Entry points: `run_eval(options)` (used by the standalone `unirelo_eval` and by `unirelo eval`),
// `add_eval_cli_options(app, options)` to expose every field as a command-line flag.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "unirelo/metrics.hpp"

namespace CLI {
class App;
}

namespace unirelo::eval {

/// One evaluated policy = one row of the output tables.
struct PolicySpec {
  /// Row label (method or ablation variant, e.g. "Full UniReLo", "Hard-gated Routing").
  std::string label;
  /// "zero" (zero action: every joint tracks its default angle by PD), "untrained" (a freshly
  /// initialised random MLP, fixed seed), or the path of a TorchScript file exported by
  /// `unirelo export` (sidecar JSON: `<path>.json`, else the path with its extension replaced
  /// by `.json`; a policy with fewer joints names them in the sidecar's "joint_names").
  std::string source;
  /// True when the label was derived from the file name (no "LABEL="): run_eval then uses the
  /// sidecar's "variant" (e.g. "hard_gated") as the row label if it has one.
  bool auto_label = false;
};

/// Parse "LABEL=SOURCE" or just "SOURCE" (label = SOURCE's file stem).
/// @throws std::invalid_argument on an empty label or source.
[[nodiscard]] PolicySpec parse_policy_spec(const std::string& text);

/// Which protocols to run.
enum class Protocol { kZeroCommand, kContinuousCommand, kBoth };

struct EvalOptions {
  // --- what to evaluate ------------------------------------------------------------------------
  std::vector<PolicySpec> policies;          ///< empty → {"zero", "untrained"}.
  Protocol protocol = Protocol::kBoth;
  std::vector<std::string> terrains = {"flat", "gravel", "slope10", "slope15"};
  std::vector<std::string> postures = {"prone", "supine", "side"};  ///< "standing" also accepted.

  // --- sample size (paper: 5 seeds × 200 trials per posture-terrain combination) -----------------
  int seeds = 2;
  int trials = 8;                            ///< per posture × terrain × seed.
  std::uint64_t base_seed = 1;               ///< seed s uses base_seed + s; same → same numbers.
  int threads = 0;                           ///< TBB threads for the VecEnv (0 = all cores).
  int batch_envs = 64;                       ///< max envs stepped together per VecEnv.
  bool domain_randomization = true;          ///< sim DR (mass, friction, gravel, noise, delay).
  bool pushes = false;                       ///< random pushes (off: TTF measures the policy alone).
  std::string templates_path;                ///< fallen-pose templates; empty = g1sim default.
  std::string model_path;                    ///< G1 URDF; empty = g1sim default.
  /// Physics engine under the G1 task: "bullet", "mujoco", or "both" (sim2sim: the whole evaluation
  /// in each engine from the same start states, into out_dir/bullet and out_dir/mujoco, plus
  /// out_dir/sim2sim.md side by side).
  std::string sim = "bullet";

  // --- protocol parameters -----------------------------------------------------------------------
  double horizon_s = 10.0;                   ///< episode horizon [s].
  /// Stable-upright and secondary-fall condition (library defaults, see docs/parameters.md).
  unirelo::UprightCondition<double> upright;
  /// Eq. (15) v_ref / ω_ref, the settle delay and length of 𝒯_c, and the RTSR CTE bound.
  unirelo::TrackingParams<double> tracking;
  double forward_cmd = 0.25;                 ///< Protocol B forward command [m/s] (Sec. IV-C).
  /// The Protocol B command's lateral [m/s] and yaw-rate [rad/s] parts: 0, the paper's protocol.
  /// Only `unirelo rollout` sets them (--lateral-cmd, --yaw-cmd), to record walks under other
  /// commands, e.g. as reference clips (docs/motions.md).
  double lateral_cmd = 0.0;
  double yaw_cmd = 0.0;

  // --- output ------------------------------------------------------------------------------------
  std::string out_dir = "eval_out";          ///< tables (.md/.csv) and figure CSVs go here.
  bool figures = true;                       ///< write the figure CSVs (fig3/5/6/7/9_*.csv).
  int fig9_policy_a = 0;                     ///< Fig. 9: indices into `policies`.
  int fig9_policy_b = -1;                    ///< -1: the policy after a (a itself if there is none).
  std::string fig9_terrain = "slope10";
  std::string fig9_posture = "prone";
  bool verbose = false;

  // --- recording (examples/viewer) ---------------------------------------------------------------
  /// Non-empty: write every trial (of both protocols) as a rollout file (eval/rollout.hpp) into this
  /// directory, plus index.json listing them (the viewer's trial list).
  std::string record_dir;
  int record_trials = 0;                     ///< record only trials with index < this (≤ 0: all).
};

/// One trial recorded to one file (`unirelo rollout`): trial `trial` of seed `seed_index` of the
/// evaluator's job list for (terrain, posture) with base seed `seed`, run for `seconds`. With the
/// evaluation's --seed, --no-dr, --pushes and --sim it replays that row of trials.csv bit for bit.
struct RolloutOptions {
  std::string policy = "zero";               ///< LABEL=SOURCE or SOURCE, as --policy of the evaluator.
  std::string terrain = "flat";
  std::string posture = "standing";          ///< prone | supine | side | standing.
  double seconds = 10.0;
  std::string out = "trial.rollout";
  std::uint64_t seed = 1;
  int seed_index = 0;                        ///< the "seed" column of trials.csv (0 .. seeds-1).
  int trial = 0;
  bool command_protocol = false;             ///< Protocol B command u = [forward_cmd, 0, 0].
  bool pushes = false;                       ///< as the evaluator's --pushes.
  std::string sim = "bullet";                ///< bullet | mujoco, as the evaluator's --sim.
  double forward_cmd = 0.25;
  double lateral_cmd = 0.0;                  ///< Protocol B command v_y [m/s] (rollout only).
  double yaw_cmd = 0.0;                      ///< Protocol B command ω_z [rad/s] (rollout only).
  bool domain_randomization = true;
  std::string templates_path;
  std::string model_path;
};

/// Run the configured protocols, print the Markdown tables to stdout and write
///   out_dir/report.md, out_dir/table2.{md,csv,tex}, out_dir/table3.{md,csv,tex}, out_dir/trials.csv (one row per trial)
/// and, if `figures`, out_dir/fig*.csv. Returns 0 on success, non-zero (with a message on
/// stderr) on bad options or an unloadable policy file.
int run_eval(const EvalOptions& options);

/// options.sim == "both": run_eval in Bullet and in MuJoCo (out_dir/bullet, out_dir/mujoco), then
/// out_dir/sim2sim.md and .csv. Returns run_eval's exit codes (0 = both ran).
int run_sim2sim(const EvalOptions& options);

/// The side-by-side table of two evaluations of the same policies and start states (their
/// trials.csv): SR, TTS, TTF and the secondary-fall rate per policy, protocol, terrain and posture,
/// RTSR, ASM and CTE for Protocol B. @throws std::runtime_error naming the file and line if a file is
/// missing or malformed, or if the two runs did not start from the same states.
[[nodiscard]] std::string sim2sim_table(const std::string& trials_a, const std::string& name_a,
                                        const std::string& trials_b, const std::string& name_b);

/// Register every EvalOptions field as a flag on `app` (--policy LABEL=SOURCE (repeatable),
/// --protocol zero|command|both, --terrains, --postures, --seeds, --trials, --seed, --threads,
/// --horizon, --out, ...). The caller then calls run_eval(options) after app parsing.
void add_eval_cli_options(CLI::App& app, EvalOptions& options);

/// Records one trial to options.out (prints its outcome). Returns 0 on success, non-zero with a
/// message on stderr on bad options or an unloadable policy.
int run_rollout(const RolloutOptions& options);

/// Register the RolloutOptions flags (--policy, --terrain, --posture, --seconds, --out, --seed,
/// --trial, --command, --no-dr, ...) on `app`.
void add_rollout_cli_options(CLI::App& app, RolloutOptions& options);

}  // namespace unirelo::eval
