// recipe.hpp — a run's stages: the config's `schedule:` applied as the env steps pass. A stage
// begins when the config at the current env-step count differs from the one the trainer runs; the
// trainer is then checkpointed, rebuilt under the new config and restored, exactly as a resume with
// those keys would do, and the change is logged. So one config defines the whole run, and a resume
// (for time) re-derives its stage from the checkpoint's step count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "trainer/comm.hpp"
#include "trainer/config.hpp"
#include "trainer/trainer.hpp"

namespace trainer {

/// Moves `tr` to the stage of its env-step count and schedule clock. If
/// config_at(current, tr->env_steps(), tr->schedule_clock()) equals
/// `current` nothing happens and "" is returned. Otherwise: `tr` is saved to `ckpt` (every rank
/// takes part; rank 0 writes), rebuilt by `make_trainer` under the new config, restored from
/// `ckpt`, and `current` becomes the new config; returns config_changes(old, new).
/// @throws std::runtime_error when the stage changes the log's columns (e.g. start.below_floor
/// between 0 and > 0): a log has one header for the whole run.
std::string enter_stage(std::unique_ptr<Trainer>& tr, TrainConfig& current, const std::string& ckpt, Comm* comm,
                        bool writer);

}  // namespace trainer
