// run_log.hpp — train_log.csv as the training driver writes it (internal to the app).
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "trainer/comm.hpp"
#include "trainer/config.hpp"
#include "trainer/trainer.hpp"

namespace trainer {

/// The run's train_log.csv: opened fresh (truncated, header written) or for appending (resume).
/// Each row is written with %.9g per value, an empty field for a non-finite one, and flushed.
class TrainLog {
 public:
  /// @throws std::runtime_error if `path` cannot be opened for writing.
  TrainLog(const std::string& path, bool fresh, const std::vector<std::string>& columns);
  void write(const std::vector<double>& row);

 private:
  std::ofstream out_;
};

/// Per-iteration cost figures of a data-parallel run (medians written to <out>/parallel.json).
struct ParallelStats {
  std::vector<double> iter_s, steps_per_s, comm_s[Comm::kChannels], bytes, calls, other_calls;
  CommStats last[Comm::kChannels];
  std::uint64_t last_gradient_calls = 0;
  /// After an iteration: its seconds, env steps/s, and the trainer's gradient all-reduces so far
  /// (Trainer::gradient_collectives; the other collectives are the merges and checks).
  void sample(const Comm& c, double iteration_s, double sps, std::uint64_t gradient_calls);
  [[nodiscard]] nlohmann::json json(const Comm& c, const TrainConfig& cfg) const;
};

/// Columns of <out>/amp_separation.csv (one row per branch and rank, appended at every checkpoint).
[[nodiscard]] const std::vector<std::string>& amp_separation_columns();
/// Appends the `top` most separating AMP features of every branch at this iteration (the file gets
/// its header when new): iteration, env_steps, branch, rank, feature, name, auc, separation, and
/// the reference and gate-weighted policy mean and std in raw units. Names from `env`.
/// @throws std::runtime_error naming `path` if it cannot be written.
void append_amp_separation(const std::string& path, int iteration, std::int64_t env_steps,
                           const std::vector<Trainer::BranchSeparation>& report, const TrainEnv& env, int top);

/// One evaluation of summary.json: the get-up rate of fallen starts as the headline, success per
/// start kind and per start label, returns and α.
[[nodiscard]] nlohmann::json eval_json(const EvalSummary& e);

}  // namespace trainer
