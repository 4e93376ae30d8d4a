// eval_limits.hpp (eval-internal) — the ranges of the evaluator's options, shared by the CLI flags
// (cli.cpp) and the checks of run_eval / run_rollout (eval.cpp), so a value set in code meets the
// same bounds as one typed on the command line.
#pragma once

namespace unirelo::eval::limits {

inline constexpr int kMaxSeeds = 1000;
inline constexpr int kMaxTrials = 100000;           ///< per posture × terrain × seed.
inline constexpr long long kMaxJobs = 10000000;     ///< terrains × postures × seeds × trials.
inline constexpr int kMaxThreads = 256;
inline constexpr int kMaxBatchEnvs = 4096;
inline constexpr int kMaxPolicies = 64;
inline constexpr double kMinHorizon = 0.02;         ///< one control step [s].
inline constexpr double kMaxHorizon = 3600.0;       ///< one hour of simulated time [s].
inline constexpr double kMaxCommand = 5.0;          ///< |forward command| [m/s].

}  // namespace unirelo::eval::limits
