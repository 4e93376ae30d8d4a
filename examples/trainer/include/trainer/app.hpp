// trainer/app.hpp — the `unirelo` program's subcommands as functions (main.cpp only parses the CLI).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "trainer/comm.hpp"
#include "trainer/config.hpp"
#include "trainer/trainer.hpp"

namespace trainer {

/// Builds the Trainer with the backend named by cfg.env.backend ("g1" needs the sim + motion parts).
/// With a communicator of K > 1 ranks, this rank's env holds env.num_envs / K envs seeded with
/// rank_seed(run.seed, rank), and the trainer is data parallel (Trainer::set_comm).
/// @throws std::runtime_error if the backend is not available in this build; CollectiveError if
/// the envs do not split over the ranks.
[[nodiscard]] std::unique_ptr<Trainer> make_trainer(const TrainConfig& cfg, Comm* comm = nullptr);

/// The config of rank `rank`'s share of the envs: env.num_envs / ranks envs, run.seed replaced by
/// rank_seed(run.seed, rank). @throws CollectiveError when ranks > env.num_envs, when env.num_envs
/// is not a multiple of ranks, or when a rank's batch has fewer samples than ppo.minibatches.
[[nodiscard]] TrainConfig rank_env_config(const TrainConfig& cfg, int rank, int ranks);

/// Rank 0 broadcasts its config text; a rank whose own differs is named with the first differing
/// key. @throws CollectiveError (on every rank) on a mismatch.
void check_same_config(const TrainConfig& cfg, Comm& comm);

/// `train` / `resume`: runs until cfg.run.iterations, writing <out>/train_log.csv,
/// <out>/checkpoint.bin (every run.checkpoint_every iterations and at the end), <out>/config.yaml and,
/// when run.eval_episodes > 0, <out>/summary.json (untrained vs trained policy). Returns 0 on success.
/// First removes checkpoint temporaries of dead writers in <out>. On resume it truncates the log to
/// the checkpoint's iteration (rows a killed run wrote after its last checkpoint are run again),
/// continues wall_s from the last kept row, and appends one line to <out>/resumes.txt: the iteration,
/// the checkpoint path and every config key the resume changed ("key: old -> new", " | "-separated).
/// With `comm` (data parallel, trainer/comm.hpp) every rank trains and rank 0 alone writes; an MPI
/// run also writes <out>/parallel.json (median cost figures per iteration).
int run_training(const TrainConfig& cfg, const std::string& out_dir, const std::string& resume_checkpoint,
                 Comm* comm = nullptr);

/// Keeps the header and the rows of iteration <= `iteration` of a train_log.csv (an unterminated last
/// line is dropped), rewriting the file atomically when anything is dropped. When the file's header
/// differs from `columns` (a resume that adds or drops a column, e.g. the "clip_low" start label),
/// the file is rewritten under `columns`: old values are kept by column name, new columns are empty.
/// Returns the wall_s of the last kept row (0 without one, or if the file does not exist).
double truncate_log_to_iteration(const std::string& csv_path, int iteration, const std::vector<std::string>& columns);

/// The keys whose to_yaml value differs, as "key: old -> new" joined by " | " (empty if none).
[[nodiscard]] std::string config_changes(const TrainConfig& before, const TrainConfig& after);

}  // namespace trainer
