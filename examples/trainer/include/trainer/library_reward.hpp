// trainer/library_reward.hpp — RewardStage backed by the library's reward pipeline
// (unirelo/pipeline.hpp): every term of Eq. (1) from the simulator's StepSignals, style applied
// from the discriminators' Φ. Variants map to PipelineParams (gate_mode, use_tcg).
#pragma once

#include <memory>

#include "trainer/config.hpp"
#include "trainer/env.hpp"

namespace trainer {

/// `control_dt` [s] is the env's control step; the gait aid's air clocks advance by it.
/// @throws std::invalid_argument unless control_dt > 0.
[[nodiscard]] std::unique_ptr<RewardStage> make_library_reward(int num_envs, const TrainConfig& cfg,
                                                               double control_dt = 0.02);

}  // namespace trainer
