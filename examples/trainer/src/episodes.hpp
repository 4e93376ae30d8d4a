// episodes.hpp — the runner's episode room (internal): the running episode of every env, the rule
// that ends it (time-out, fall termination, blow-up, non-finite step), the time-out bootstrap and
// the outcome a finished episode reports to the shared learning state. The functions are runner
// members (Trainer::Impl, runner.hpp) defined in episodes.cpp; this header holds the records.
#pragma once

#include <array>
#include <vector>

#include "start_policy.hpp"

namespace trainer {

/// A finished (not blown-up) episode as the shared learning state sees it: what the TPP sampler,
/// the clip curriculum, the assist schedule and the episode log are told. Data-parallel ranks
/// exchange these once per iteration and apply all of them in rank order (sync.cpp).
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

/// What one iteration's rollout adds to its log row: reward and gate sums over every (step, env),
/// logging terms, and the finished episodes (filled by the rollout and episode rooms, read by the
/// log row; data parallel: summed over ranks first).
struct RolloutSums {
  std::vector<double> terms;
  double alpha = 0, reward = 0;
  std::array<double, 3> gates{0, 0, 0};
  int finished = 0;
  double finished_success = 0;
  /// The walking probe's sums over the steps of standing starts with a planar command
  /// (tracking_cost.hpp: walk_probe): Σ ‖v − u‖, Σ ‖u‖ and Σ v·u/‖u‖.
  double walk_err = 0, walk_cmd = 0, walk_along = 0;
};

}  // namespace trainer
