// trainer/app.hpp — the `unirelo` program's subcommands as functions (main.cpp only parses the CLI).
#pragma once

#include <memory>
#include <string>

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
/// With `comm` (data parallel, trainer/comm.hpp) every rank trains and rank 0 alone writes; an MPI
/// run also writes <out>/parallel.json (median cost figures per iteration).
int run_training(const TrainConfig& cfg, const std::string& out_dir, const std::string& resume_checkpoint,
                 Comm* comm = nullptr);

}  // namespace trainer
