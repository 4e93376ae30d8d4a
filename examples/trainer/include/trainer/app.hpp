// trainer/app.hpp — the `unirelo` program's subcommands as functions (main.cpp only parses the CLI).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "trainer/config.hpp"
#include "trainer/trainer.hpp"

namespace trainer {

/// Builds the Trainer with the backend named by cfg.env.backend ("g1" needs the sim + motion parts).
/// @throws std::runtime_error if the backend is not available in this build.
[[nodiscard]] std::unique_ptr<Trainer> make_trainer(const TrainConfig& cfg);

/// `train` / `resume`: runs until cfg.run.iterations, writing <out>/train_log.csv,
/// <out>/checkpoint.bin (every run.checkpoint_every iterations and at the end), <out>/config.yaml and,
/// when run.eval_episodes > 0, <out>/summary.json (untrained vs trained policy). Returns 0 on success.
/// First removes checkpoint temporaries of dead writers in <out>. On resume it truncates the log to
/// the checkpoint's iteration (rows a killed run wrote after its last checkpoint are run again),
/// continues wall_s from the last kept row, and appends one line to <out>/resumes.txt: the iteration,
/// the checkpoint path and every config key the resume changed ("key: old -> new", " | "-separated).
int run_training(const TrainConfig& cfg, const std::string& out_dir, const std::string& resume_checkpoint);

/// Keeps the header and the rows of iteration <= `iteration` of a train_log.csv (an unterminated last
/// line is dropped), rewriting the file atomically when anything is dropped. Returns the wall_s of
/// the last kept row (0 without one, or if the file does not exist).
double truncate_log_to_iteration(const std::string& csv_path, int iteration, const std::vector<std::string>& columns);

/// The keys whose to_yaml value differs, as "key: old -> new" joined by " | " (empty if none).
[[nodiscard]] std::string config_changes(const TrainConfig& before, const TrainConfig& after);

}  // namespace trainer
