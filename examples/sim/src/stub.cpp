// Temporary stub bodies so dependents can link while the implementation lands.
#include <stdexcept>

#include "g1sim/g1sim.hpp"

namespace g1sim {
struct VecEnv::Impl {};
VecEnv::VecEnv(const SimConfig&) { throw std::runtime_error("g1sim: not implemented yet"); }
VecEnv::~VecEnv() = default;
int VecEnv::num_envs() const noexcept { return 0; }
const SimConfig& VecEnv::config() const noexcept { static SimConfig c; return c; }
void VecEnv::reset(int, const ResetSpec&) {}
void VecEnv::reset_all(const ResetSpec&) {}
void VecEnv::step(const float*) {}
void VecEnv::step(const double*) {}
const EnvSignals& VecEnv::signals(int) const { static EnvSignals s; return s; }
const float* VecEnv::observations() const noexcept { return nullptr; }
const TemplateSet& VecEnv::templates() const noexcept { static TemplateSet t; return t; }
int VecEnv::blowups() const noexcept { return 0; }
bool VecEnv::blew_up(int) const { return false; }
double VecEnv::terrain_height(int, double, double) const { return 0; }
Eigen::Vector3d VecEnv::terrain_normal(int, double, double) const { return Eigen::Vector3d::UnitZ(); }
double VecEnv::model_mass() const noexcept { return 0; }
double VecEnv::physics_seconds() const noexcept { return 0; }
double VecEnv::signals_seconds() const noexcept { return 0; }
void VecEnv::set_timing(bool) {}
void VecEnv::debug_poke_joint_velocity(int, int, double) {}
TemplateSet TemplateSet::load(const std::string&) { return {}; }
void TemplateSet::save(const std::string&, const std::string&) const {}
const std::array<const char*, kNumJoints>& joint_names() { static std::array<const char*, kNumJoints> n{}; return n; }
JointArray default_pose() { return {}; }
Gains::Gains() : kp{}, kd{} {}
const char* site_name(Site) noexcept { return ""; }
const char* posture_name(Posture) noexcept { return ""; }
std::string default_model_path() { return G1SIM_MODEL_DIR "/g1_29dof.urdf"; }
std::string default_templates_path() { return G1SIM_DATA_DIR "/g1_fallen.txt"; }
}  // namespace g1sim
