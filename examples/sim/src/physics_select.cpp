// physics_select.cpp — SimConfig::physics → backend (Bullet always; MuJoCo when the build found it).
#include "physics_select.hpp"

#include <stdexcept>
#include <string>

#include "bullet_physics.hpp"
#ifdef G1SIM_HAS_MUJOCO
#include "mujoco/mujoco_physics.hpp"
#endif

namespace g1sim {

const char* physics_name(Physics p) noexcept { return p == Physics::kMujoco ? "mujoco" : "bullet"; }

Physics physics_from_name(const std::string& name) {
  if (name == "bullet") return Physics::kBullet;
  if (name == "mujoco") return Physics::kMujoco;
  throw std::invalid_argument("unknown physics engine '" + name + "' (expected bullet or mujoco)");
}

bool has_physics(Physics p) noexcept {
#ifdef G1SIM_HAS_MUJOCO
  (void)p;
  return true;
#else
  return p == Physics::kBullet;
#endif
}

namespace detail {

std::unique_ptr<PhysicsBackend> make_physics_backend(const ModelDesc& model, const SimConfig& cfg) {
  switch (cfg.physics) {
    case Physics::kBullet: return make_bullet_backend(model, cfg);
    case Physics::kMujoco:
#ifdef G1SIM_HAS_MUJOCO
      return make_mujoco_backend(model, cfg);
#else
      throw std::runtime_error("this build has no MuJoCo (install libmujoco-dev and reconfigure)");
#endif
  }
  throw std::runtime_error("unknown SimConfig::physics value");
}

}  // namespace detail
}  // namespace g1sim
