// trainer/g1_backend.hpp — the real backend: g1sim::VecEnv (Bullet G1), the motion part's AMP
// observation and reference windows, and the library reward pipeline.
#pragma once

#include <memory>
#include <string>
#include <vector>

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

/// PD probe of the get-up clips (docs/getup.md, stage 0): every clip × assist force × slow-down
/// factor in its own env, started from the clip's first frame at rest; the PD targets follow the
/// clip (then hold its last frame) with HoST's assist window of AssistConfig at the given force.
struct ProbeOptions {
  std::vector<double> forces{0, 100, 200};  ///< peak assist force [N]
  std::vector<double> slowdowns{1.0, 1.5};  ///< clip time stretch (2 = half speed)
  double hold_seconds = 3.0;                ///< after the clip's end
};
/// Prints one row per (clip, force, slow-down) to stdout: max and final pelvis height, final o,
/// whether and when the stable-upright condition held. Returns 0.
int run_getup_probe(const TrainConfig& cfg, const ProbeOptions& options);

}  // namespace trainer
