// recorder.hpp (eval-internal) — the rollout recorder: a TrialObserver of run_trials that keeps one
// eval::Rollout per recorded trial and writes it (eval/rollout.hpp) when the trial ends, plus the
// entries of the evaluation directory's index.json (the viewer's trial list).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/rollout.hpp"
#include "runner.hpp"
#include "unirelo/energy.hpp"

namespace unirelo::eval {

/// What the header says about the policy and the protocol of the recorded trials.
struct RecordContext {
  std::string policy_label;    ///< table row label.
  std::string policy_source;   ///< "zero", "untrained" or the .pt path.
  std::string policy_describe; ///< Policy::describe().
  bool command_protocol = false;  ///< Protocol B (u = [forward_cmd, 0, 0]) instead of A (zero command).
};

/// The float32 channels of a recorded frame, in file order: t, base pose (p_WB, quat_WB as w x y z),
/// h, o, the command u, the 29 joint angles "q.<joint name>", then every row of the library's
/// unirelo::RewardBreakdown (α, gates, margin, energy, reward terms; names in docs/viewer.md).
[[nodiscard]] const std::vector<std::string>& rollout_channels();

class RolloutRecorder final : public TrialObserver {
 public:
  /// Records the trials of `jobs` whose trial index is < max_trials (≤ 0: all) into `dir`
  /// (created if needed). File names: <policy>_<protocol>_<terrain>_<posture>_s<seed>_t<trial>.rollout.
  RolloutRecorder(const EvalOptions& options, const std::vector<TrialJob>& jobs, RecordContext context,
                  std::string dir, int max_trials);

  /// Write the (single) recorded trial to exactly this path instead of dir/<name>.
  void set_single_file(std::string path) { single_file_ = std::move(path); }

  void on_step(std::size_t job, int step, const g1sim::VecEnv& env, int e) override;
  void on_trial_end(std::size_t job, const TrialOutcome& outcome) override;

  /// One index.json entry per written file (file, policy, protocol, terrain, posture, seed, trial,
  /// stood, tts, fell, ttf, blew_up, frames, bytes).
  [[nodiscard]] const nlohmann::json& entries() const noexcept { return entries_; }

 private:
  [[nodiscard]] bool wanted(std::size_t job) const;
  void start(std::size_t job, const g1sim::VecEnv& env, int e, Rollout& r) const;

  const EvalOptions& o_;
  const std::vector<TrialJob>& jobs_;
  RecordContext ctx_;
  std::string dir_;
  std::string single_file_;
  int max_trials_;
  unirelo::PotentialTracker<double> potential_;
  std::map<std::size_t, Rollout> live_;
  nlohmann::json entries_ = nlohmann::json::array();
};

/// Writes dir/index.json: {"format": "unirelo-eval-index", "version": 1, "trials": [...]} with
/// `entries` (what RolloutRecorder::entries() returns, concatenated over policies and protocols).
/// @throws std::runtime_error if it cannot be written.
void write_record_index(const std::string& dir, const nlohmann::json& entries, const EvalOptions& options);

}  // namespace unirelo::eval
