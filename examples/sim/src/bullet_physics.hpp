// bullet_physics.hpp (private) — the Bullet (float64, Featherstone multibody) implementation of the
// physics interface g1sim/physics.hpp.
#pragma once

#include <memory>

#include "g1sim/physics.hpp"
#include "model.hpp"

namespace g1sim::detail {

/// A backend making one btMultiBodyDynamicsWorld per env from the model. Keeps a reference to the
/// model and the config: both must outlive it and its worlds.
[[nodiscard]] std::unique_ptr<PhysicsBackend> make_bullet_backend(const ModelDesc& model, const SimConfig& cfg);

}  // namespace g1sim::detail
