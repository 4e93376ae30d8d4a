// trainer/app.hpp — the `unirelo` program's subcommands as functions (main.cpp only parses the CLI).
#pragma once

#include <memory>
#include <string>

#include "trainer/config.hpp"
#include "trainer/trainer.hpp"

namespace trainer {

/// Builds the Trainer with the backend named by cfg.env.backend ("g1" needs the sim + motion parts).
/// @throws std::runtime_error if the backend is not available in this build.
[[nodiscard]] std::unique_ptr<Trainer> make_trainer(const TrainConfig& cfg);

/// `train` / `resume`: runs until cfg.run.iterations, writing <out>/train_log.csv,
/// <out>/checkpoint.bin (every run.checkpoint_every iterations and at the end), <out>/config.yaml and,
/// when run.eval_episodes > 0, <out>/summary.json (untrained vs trained policy). Returns 0 on success.
int run_training(const TrainConfig& cfg, const std::string& out_dir, const std::string& resume_checkpoint);

}  // namespace trainer
