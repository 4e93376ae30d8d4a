// log_row.hpp — the runner's log room (internal): one train_log.csv row, built by column name.
// Trainer::Impl::fill_row (log_row.cpp) is the one place that names a column and gives its value;
// the header is the names of a row filled from empty figures, so names and values cannot drift.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "amp.hpp"
#include "episodes.hpp"

namespace trainer {

/// A log row under construction: (name, value) pairs in column order.
class LogRow {
 public:
  /// Appends the column `name` with `value` (NaN: an empty CSV field).
  void put(std::string name, double value) {
    names_.push_back(std::move(name));
    values_.push_back(value);
  }
  [[nodiscard]] const std::vector<std::string>& names() const noexcept { return names_; }
  [[nodiscard]] std::vector<double> take_values() { return std::move(values_); }

 private:
  std::vector<std::string> names_;
  std::vector<double> values_;
};

/// One iteration's figures for its log row: the rollout's sums, the two updates' statistics, the
/// event counters and the timing. Data parallel: job-wide (sync.cpp merges them before the row).
struct RowFigures {
  RolloutSums sums;
  std::vector<double> ppo = std::vector<double>(6, 0.0);  ///< PpoUpdate::update: losses, entropy, kl, lr, std
  DiscStats disc{};
  long blowups = 0, nonfinite = 0;
  double samples = 0;    ///< env steps of the iteration (job-wide)
  double seconds = 0;    ///< wall seconds of the iteration
  double t_ppo = 0, t_disc = 0;
};

}  // namespace trainer
