// physics_select.hpp (private) — the engine named by SimConfig::physics.
#pragma once

#include <memory>

#include "g1sim/physics.hpp"
#include "model.hpp"

namespace g1sim::detail {

/// The backend of cfg.physics. @throws std::runtime_error if this build lacks that engine.
[[nodiscard]] std::unique_ptr<PhysicsBackend> make_physics_backend(const ModelDesc& model, const SimConfig& cfg);

}  // namespace g1sim::detail
