// cli.cpp — EvalOptions ↔ CLI11 flags (shared by `unirelo_eval` and `unirelo eval`). Every numeric
// flag carries its range; a value outside it is refused with the range in the message.
#include <CLI/CLI.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "eval/eval.hpp"
#include "eval_limits.hpp"

namespace unirelo::eval {
namespace {

std::string num_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// A finite number in [lo, hi]; the message names the range ("1e+08 is outside [0.02, 3600]").
CLI::Validator in_range(double lo, double hi) {
  const std::string range = "[" + num_text(lo) + ", " + num_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          return "\"" + text + "\" is not a number in " + range;
        }
        if (used != text.size()) return "\"" + text + "\" is not a number in " + range;
        if (!std::isfinite(v) || v < lo || v > hi) return text + " is outside " + range;
        return std::string();
      },
      range, "RANGE");
}

/// A whole number ≥ 0 (for the unsigned seeds: "-1" would otherwise wrap to 2^64 − 1).
CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
          return "\"" + text + "\" is not a whole number in [0, 18446744073709551615]";
        return std::string();
      },
      "[0, 2^64-1]", "SEED");
}

}  // namespace

void add_eval_cli_options(CLI::App& app, EvalOptions& o) {
  app.add_option_function<std::vector<std::string>>(
         "--policy,-p",
         [&o](const std::vector<std::string>& v) {
           o.policies.clear();
           try {
             for (const auto& s : v) o.policies.push_back(parse_policy_spec(s));
           } catch (const std::invalid_argument& e) {
             throw CLI::ValidationError("--policy", e.what());
           }
         },
         "Policy as LABEL=SOURCE (repeatable): SOURCE = zero | untrained | an exported policy file, "
         "TorchScript .pt or ONNX .onnx (sidecar <file>.json or policy.json beside it). Default: zero and "
         "untrained")
      ->take_all();
  const std::map<std::string, Protocol> protocols{
      {"zero", Protocol::kZeroCommand}, {"command", Protocol::kContinuousCommand}, {"both", Protocol::kBoth}};
  app.add_option("--protocol", o.protocol, "zero (Table II) | command (Table III) | both")
      ->transform(CLI::CheckedTransformer(protocols, CLI::ignore_case));
  app.add_option("--terrains", o.terrains, "Terrains (comma separated, each once): flat,gravel,slope10,slope15")
      ->delimiter(',')->capture_default_str();
  app.add_option("--postures", o.postures, "Initial postures (comma separated, each once): prone,supine,side[,standing]")
      ->delimiter(',')->capture_default_str();
  app.add_option("--seeds", o.seeds, "Independent seeds (paper: 5)")
      ->capture_default_str()->check(in_range(1, limits::kMaxSeeds));
  app.add_option("--trials", o.trials, "Trials per posture-terrain combination per seed (paper: 200)")
      ->capture_default_str()->check(in_range(1, limits::kMaxTrials));
  app.add_option("--seed", o.base_seed, "Base seed (seed s uses base + s)")
      ->capture_default_str()->check(non_negative_integer());
  app.add_option("--threads", o.threads, "Sim threads (0 = all cores)")
      ->capture_default_str()->check(in_range(0, limits::kMaxThreads));
  app.add_option("--batch-envs", o.batch_envs, "Envs stepped together (no effect on the results)")
      ->capture_default_str()->check(in_range(1, limits::kMaxBatchEnvs));
  app.add_option("--horizon", o.horizon_s, "Episode horizon [s]")
      ->capture_default_str()->check(in_range(limits::kMinHorizon, limits::kMaxHorizon));
  app.add_flag("!--no-dr", o.domain_randomization, "Disable domain randomization");
  app.add_flag("--pushes", o.pushes, "Enable random pushes during evaluation");
  app.add_option("--templates", o.templates_path, "Fallen-pose template file (default: g1sim's)");
  app.add_option("--model", o.model_path, "G1 URDF (default: g1sim's)");
  app.add_option("--sim", o.sim, "Physics engine: bullet | mujoco | both (sim2sim table in OUT/sim2sim.md)")
      ->check(CLI::IsMember({"bullet", "mujoco", "both"}))->capture_default_str();
  app.add_option("--h-min", o.upright.h_min, "Upright: min terrain-relative base height [m]")
      ->capture_default_str()->check(in_range(0, 2));
  app.add_option("--o-min", o.upright.o_min, "Upright: min uprightness n_W.z_B")
      ->capture_default_str()->check(in_range(-1, 1));
  app.add_option("--hold", o.upright.t_hold, "Upright must hold this long [s]")
      ->capture_default_str()->check(in_range(0, limits::kMaxHorizon));
  app.add_option("--h-fall", o.upright.h_fall, "Fall: base height below [m]")
      ->capture_default_str()->check(in_range(0, 2));
  app.add_option("--o-fall", o.upright.o_fall, "Fall: uprightness below")
      ->capture_default_str()->check(in_range(-1, 1));
  app.add_option("--forward-cmd", o.forward_cmd, "Protocol B forward command [m/s]")
      ->capture_default_str()->check(in_range(-limits::kMaxCommand, limits::kMaxCommand));
  app.add_option("--v-ref", o.tracking.v_ref, "Eq. (15) v_ref [m/s]")->capture_default_str()->check(in_range(1e-6, 100));
  app.add_option("--w-ref", o.tracking.w_ref, "Eq. (15) omega_ref [rad/s]")
      ->capture_default_str()->check(in_range(1e-6, 100));
  app.add_option("--settle", o.tracking.settle_delay, "T_c starts this long after TTS [s]")
      ->capture_default_str()->check(in_range(0, limits::kMaxHorizon));
  app.add_option("--track-duration", o.tracking.eval_duration, "Length of T_c [s]")
      ->capture_default_str()->check(in_range(0, limits::kMaxHorizon));
  app.add_option("--cte-max", o.tracking.cte_max, "RTSR: max mean CTE over T_c")
      ->capture_default_str()->check(in_range(0, 1e6));
  app.add_option("--out,-o", o.out_dir, "Output directory")->capture_default_str();
  app.add_flag("!--no-figures", o.figures, "Do not write the figure CSVs");
  app.add_option("--fig9-a", o.fig9_policy_a, "Fig. 9: first policy (index into the --policy list)")
      ->capture_default_str()->check(in_range(0, limits::kMaxPolicies - 1));
  app.add_option("--fig9-b", o.fig9_policy_b, "Fig. 9: second policy (index; -1 = the next one, if any)")
      ->capture_default_str()->check(in_range(-1, limits::kMaxPolicies - 1));
  app.add_option("--fig9-terrain", o.fig9_terrain, "Fig. 9 terrain")->capture_default_str();
  app.add_option("--fig9-posture", o.fig9_posture, "Fig. 9 posture")->capture_default_str();
  app.add_flag("--verbose,-v", o.verbose, "Log sim blow-ups");
  app.add_option("--record", o.record_dir,
                 "Write every trial as a rollout file into DIR, with DIR/index.json (`unirelo view DIR`)");
  app.add_option("--record-trials", o.record_trials, "Record only trials with index < N per cell and seed (0 = all)")
      ->capture_default_str()->check(in_range(0, limits::kMaxTrials));
}

void add_rollout_cli_options(CLI::App& app, RolloutOptions& o) {
  app.add_option("--policy,-p", o.policy,
                 "LABEL=SOURCE or SOURCE: zero | untrained | an exported .pt (TorchScript) or .onnx")
      ->capture_default_str();
  app.add_option("--terrain", o.terrain, "flat | gravel | slope10 | slope15")->capture_default_str();
  app.add_option("--posture", o.posture, "prone | supine | side | standing")->capture_default_str();
  app.add_option("--seconds", o.seconds, "Trial length [s]")
      ->capture_default_str()->check(in_range(limits::kMinHorizon, limits::kMaxHorizon));
  app.add_option("--out,-o", o.out, "Rollout file to write")->capture_default_str();
  app.add_option("--seed", o.seed, "Base seed (as the evaluator's --seed)")
      ->capture_default_str()->check(non_negative_integer());
  app.add_option("--seed-index", o.seed_index, "The trial's seed (the \"seed\" column of trials.csv)")
      ->capture_default_str()->check(in_range(0, limits::kMaxSeeds - 1));
  app.add_option("--trial", o.trial, "Trial index of the evaluator's job list (selects template and reset seed)")
      ->capture_default_str()->check(in_range(0, limits::kMaxTrials - 1));
  app.add_flag("--command", o.command_protocol, "Protocol B: forward command instead of zero");
  app.add_option("--forward-cmd", o.forward_cmd, "Protocol B forward command [m/s]")
      ->capture_default_str()->check(in_range(-limits::kMaxCommand, limits::kMaxCommand));
  app.add_option("--lateral-cmd", o.lateral_cmd, "Protocol B lateral command [m/s] (0: the paper's protocol)")
      ->capture_default_str()->check(in_range(-limits::kMaxCommand, limits::kMaxCommand));
  app.add_option("--yaw-cmd", o.yaw_cmd, "Protocol B yaw-rate command [rad/s] (0: the paper's protocol)")
      ->capture_default_str()->check(in_range(-limits::kMaxCommand, limits::kMaxCommand));
  app.add_flag("!--no-dr", o.domain_randomization, "Disable domain randomization");
  app.add_flag("--pushes", o.pushes, "Random pushes (as the evaluator's --pushes)");
  app.add_option("--sim", o.sim, "Physics engine: bullet | mujoco")
      ->check(CLI::IsMember({"bullet", "mujoco"}))->capture_default_str();
  app.add_option("--templates", o.templates_path, "Fallen-pose template file (default: g1sim's)");
  app.add_option("--model", o.model_path, "G1 URDF (default: g1sim's)");
}

}  // namespace unirelo::eval
