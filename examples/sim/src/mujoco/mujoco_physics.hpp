// mujoco_physics.hpp (private) — the MuJoCo (2.2, C API) implementation of the physics interface
// g1sim/physics.hpp: the second engine under the same G1 task (docs/integration.md).
#pragma once

#include <memory>
#include <string>

#include "g1sim/physics.hpp"
#include "model.hpp"

namespace g1sim::detail {

/// A backend compiling the G1 MJCF (make_g1_mjcf) once and giving every world its own copy of the
/// compiled model (terrain switches, randomized masses and friction are per world). Keeps
/// references to model and config: both must outlive it and its worlds.
/// @throws std::runtime_error with MuJoCo's compiler message if the model does not compile.
[[nodiscard]] std::unique_ptr<PhysicsBackend> make_mujoco_backend(const ModelDesc& model, const SimConfig& cfg);

}  // namespace g1sim::detail
