// trainer/g1_backend.hpp — the real backend: g1sim::VecEnv (Bullet G1), the motion part's AMP
// observation and reference windows, and the library reward pipeline.
#pragma once

#include <memory>

#include "trainer/config.hpp"
#include "trainer/env.hpp"

namespace trainer {

struct G1Parts {
  std::unique_ptr<TrainEnv> env;
  std::unique_ptr<ReferenceSource> refs;
  std::unique_ptr<RewardStage> reward;
};

/// @throws std::runtime_error if the model, templates or motion manifest cannot be loaded.
[[nodiscard]] G1Parts make_g1_parts(const TrainConfig& cfg);

/// Default motion manifest (examples/data/motions/manifest.txt).
[[nodiscard]] std::string default_manifest_path();

}  // namespace trainer
