// vec_env.cpp — VecEnv: a batch of G1 tasks, each over its own physics world, stepped in parallel
// with TBB; the batched observation buffers and the public API's argument checks.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "g1sim/g1sim.hpp"
#include "physics_select.hpp"
#include "g1_task.hpp"
#include "model.hpp"

namespace g1sim {

struct VecEnv::Impl {
  SimConfig cfg;
  detail::ModelDesc model;
  TemplateSet templates;
  std::unique_ptr<detail::TaskModel> task_model;
  std::unique_ptr<PhysicsBackend> backend;
  std::vector<std::unique_ptr<detail::G1Task>> tasks;
  std::vector<float> obs;
  std::vector<float> critic;  // (obs_dim + kPrivilegedDim) x N, filled on demand
  int obs_dim = kObsDim;      // kObsDim, + kClockDim with the gait clock
  bool critic_stale = true;
  std::unique_ptr<tbb::task_arena> arena;
  int blowups = 0;

  [[nodiscard]] float* obs_column(int env) { return obs.data() + static_cast<std::size_t>(env) * static_cast<std::size_t>(obs_dim); }
  detail::G1Task& task(int env) { return *tasks[static_cast<std::size_t>(env)]; }
  template <typename F>
  void run(F&& f) {
    if (arena) arena->execute(f);
    else f();
  }
  template <typename T>
  void step_all(const T* actions, const Wrench* assist);
  void fill_critic();
};

template <typename T>
void VecEnv::Impl::step_all(const T* actions, const Wrench* assist) {
  UNIRELO_THROW_UNLESS(actions != nullptr, "actions is null");
  const int n = static_cast<int>(tasks.size());
  if (assist)
    for (int i = 0; i < n; ++i)
      UNIRELO_THROW_UNLESS(assist[i].force_W.allFinite() && assist[i].torque_W.allFinite(), "assist wrench of env", i,
                           "not finite");
  critic_stale = true;
  std::vector<char> blown(static_cast<std::size_t>(n), 0);
  auto body = [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i < r.end(); ++i) {
      detail::G1Task& t = task(i);
      t.signals().blew_up = false;
      if (!t.step(actions + static_cast<std::size_t>(i) * kNumJoints, assist ? assist + i : nullptr, obs_column(i))) {
        ResetSpec spec;
        spec.terrain = t.signals().terrain;
        spec.command = t.signals().command;
        t.reset(spec, detail::Pose{}, obs_column(i));
        t.signals().blew_up = true;
        blown[static_cast<std::size_t>(i)] = 1;
      }
    }
  };
  run([&] { tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), body, tbb::simple_partitioner()); });
  for (int i = 0; i < n; ++i)
    if (blown[static_cast<std::size_t>(i)]) {
      ++blowups;
      if (cfg.log_blowups) std::fprintf(stderr, "g1sim: env %d blew up (non-finite or runaway state); reset to standing\n", i);
    }
}

void VecEnv::Impl::fill_critic() {
  const std::size_t n = tasks.size();
  const auto d = static_cast<std::size_t>(obs_dim);
  const std::size_t dc = d + kPrivilegedDim;
  critic.resize(n * dc);
  for (std::size_t i = 0; i < n; ++i) {
    const EnvSignals& s = tasks[i]->signals();
    float* col = critic.data() + i * dc;
    std::memcpy(col, obs.data() + i * d, sizeof(float) * d);
    float* p = col + d;
    const Eigen::Matrix3d R_BW = s.quat_WB.toRotationMatrix().transpose();
    auto put3 = [&](int off, const Eigen::Vector3d& v) {
      for (int k = 0; k < 3; ++k) p[off + k] = static_cast<float>(v[k]);
    };
    p[kPrivH] = static_cast<float>(s.h);
    p[kPrivO] = static_cast<float>(s.o);
    put3(kPrivVb, R_BW * s.v_WR);
    put3(kPrivWb, s.w_b);
    put3(kPrivGb, s.g_b);
    put3(kPrivCom, R_BW * (s.p_WC - s.p_WB));
    put3(kPrivComVel, R_BW * s.v_WC);
    put3(kPrivNormal, R_BW * s.n_W);
    const double inv_weight = s.mass > 0 ? 1.0 / (s.mass * 9.81) : 0.0;
    for (int k = 0; k < kNumSites; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      p[kPrivContact + k] = s.site_contact[uk] ? 1.f : 0.f;
      p[kPrivForce + k] = static_cast<float>(s.n_W.dot(s.f_WS[uk]) * inv_weight);
    }
    p[kPrivFriction] = static_cast<float>(s.friction);
  }
  critic_stale = false;
}

// ---------------------------------------------------------------------------------------------
VecEnv::VecEnv(const SimConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.cfg = config;
  UNIRELO_THROW_UNLESS(config.num_envs > 0, "num_envs =", config.num_envs);
  UNIRELO_THROW_UNLESS(config.num_threads >= 0 && config.num_threads <= 1024, "num_threads =", config.num_threads,
                       "outside [0, 1024]");
  UNIRELO_THROW_UNLESS(config.dt > 0 && config.decimation > 0, "dt =", config.dt, "decimation =", config.decimation);
  UNIRELO_THROW_UNLESS(config.dr.max_delay_steps >= 0, "max_delay_steps =", config.dr.max_delay_steps);
  UNIRELO_THROW_UNLESS(config.blowup_joint_excess > 0 && config.blowup_joint_speed > 0, "blowup_joint_excess =",
                       config.blowup_joint_excess, "blowup_joint_speed =", config.blowup_joint_speed);
  if (I.cfg.model_path.empty()) I.cfg.model_path = default_model_path();
  I.model = detail::load_model(I.cfg.model_path);
  if (!I.cfg.templates_path.empty()) I.templates = TemplateSet::load(I.cfg.templates_path);
  I.task_model = std::make_unique<detail::TaskModel>(I.cfg, I.model);
  I.backend = detail::make_physics_backend(I.model, I.cfg);
  if (config.num_threads > 0) I.arena = std::make_unique<tbb::task_arena>(config.num_threads);
  if (config.gait_clock.enabled)
    UNIRELO_THROW_UNLESS(config.gait_clock.period > 0 && std::isfinite(config.gait_clock.period) &&
                             config.gait_clock.min_command >= -1 && std::isfinite(config.gait_clock.min_command),
                         "gait_clock: period =", config.gait_clock.period, "min_command =", config.gait_clock.min_command);
  UNIRELO_THROW_UNLESS(config.slope_scale > 0 && config.slope_scale <= 1, "slope_scale =", config.slope_scale,
                       "outside (0, 1]");
  I.obs_dim = kObsDim + (config.gait_clock.enabled ? kClockDim : 0);
  I.obs.assign(static_cast<std::size_t>(config.num_envs) * static_cast<std::size_t>(I.obs_dim), 0.f);
  I.tasks.resize(static_cast<std::size_t>(config.num_envs));
  I.run([&] {
    tbb::parallel_for(0, config.num_envs, [&](int i) {
      I.tasks[static_cast<std::size_t>(i)] = std::make_unique<detail::G1Task>(*I.task_model, I.backend->make_world(), i);
      I.task(i).reset(ResetSpec{}, detail::Pose{}, I.obs_column(i));
    });
  });
}

VecEnv::~VecEnv() = default;

int VecEnv::num_envs() const noexcept { return static_cast<int>(impl_->tasks.size()); }
const SimConfig& VecEnv::config() const noexcept { return impl_->cfg; }

void VecEnv::reset(int env, const ResetSpec& spec) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(spec.template_index >= -1 && spec.template_index < impl_->templates.size(),
                       "template_index =", spec.template_index, "templates =", impl_->templates.size());
  UNIRELO_THROW_UNLESS(spec.command.allFinite(), "command not finite");
  detail::Pose pose;
  pose.psi = spec.template_index >= 0 ? &impl_->templates[spec.template_index] : nullptr;
  if (spec.standalone)  // nothing of the slot's past (world caches, terrain, gain scale) carries over
    impl_->tasks[static_cast<std::size_t>(env)] =
        std::make_unique<detail::G1Task>(*impl_->task_model, impl_->backend->make_world(), env);
  impl_->task(env).reset(spec, pose, impl_->obs_column(env));
  impl_->critic_stale = true;
}

void VecEnv::reset_all(const ResetSpec& spec) {
  for (int i = 0; i < num_envs(); ++i) reset(i, spec);
}

void VecEnv::reset_from_template(int env, const ResetSpec& spec, const FallenTemplate& psi, double lift) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(std::isfinite(lift) && lift >= 0, "lift =", lift);
  detail::Pose pose;
  pose.psi = &psi;
  pose.lift = lift;
  impl_->task(env).reset(spec, pose, impl_->obs_column(env));
  impl_->task(env).signals().template_index = -2;
  impl_->critic_stale = true;
}

void VecEnv::reset_to_state(int env, const ResetSpec& spec, const RobotState& x, bool place_on_ground) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(spec.command.allFinite(), "command not finite");
  auto finite = [](const JointArray& a) { return std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); }); };
  const bool ok = x.p_WB.allFinite() && x.quat_WB.coeffs().allFinite() && x.v_WB.allFinite() && x.w_WB.allFinite() &&
                  finite(x.q) && finite(x.qd);
  UNIRELO_THROW_UNLESS(ok && x.quat_WB.norm() > 0.5, "robot state not finite or quaternion not unit, |quat| =",
                       x.quat_WB.norm());
  detail::Pose pose;
  pose.state = &x;
  pose.place_on_ground = place_on_ground;
  impl_->task(env).reset(spec, pose, impl_->obs_column(env));
  impl_->critic_stale = true;
}

RobotState VecEnv::state(int env) const {
  const EnvSignals& s = signals(env);
  RobotState x;
  x.p_WB = s.p_WB;
  x.quat_WB = s.quat_WB;
  x.v_WB = s.v_WR;
  x.w_WB = s.w_WR;
  x.q = s.q;
  x.qd = s.qd;
  return x;
}

void VecEnv::set_gain_scale(int env, double kp_scale, double kd_scale) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(std::isfinite(kp_scale) && std::isfinite(kd_scale) && kp_scale >= 0 && kd_scale >= 0,
                       "kp_scale =", kp_scale, "kd_scale =", kd_scale);
  impl_->task(env).set_gain_scale(kp_scale, kd_scale);
}

void VecEnv::set_command(int env, const Eigen::Vector3d& command) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  impl_->task(env).signals().command = command;
}

void VecEnv::step(const float* actions) { impl_->step_all(actions, static_cast<const Wrench*>(nullptr)); }
void VecEnv::step(const double* actions) { impl_->step_all(actions, static_cast<const Wrench*>(nullptr)); }
void VecEnv::step(const float* actions, const Wrench* assist) { impl_->step_all(actions, assist); }
void VecEnv::step(const double* actions, const Wrench* assist) { impl_->step_all(actions, assist); }

const EnvSignals& VecEnv::signals(int env) const {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  return impl_->task(env).signals();
}

const float* VecEnv::observations() const noexcept { return impl_->obs.data(); }
int VecEnv::obs_dim() const noexcept { return impl_->obs_dim; }

const float* VecEnv::critic_observations() const {
  if (impl_->critic_stale) impl_->fill_critic();
  return impl_->critic.data();
}

const TemplateSet& VecEnv::templates() const noexcept { return impl_->templates; }
int VecEnv::blowups() const noexcept { return impl_->blowups; }
bool VecEnv::blew_up(int env) const { return signals(env).blew_up; }

VecEnv::ContactRowStats VecEnv::contact_row_stats() const {
  ContactRowStats s;
  for (const auto& t : impl_->tasks) {
    const ContactRowStats e = t->world().contact_row_stats();
    s.factored_rows += e.factored_rows;
    s.bullet_manifolds += e.bullet_manifolds;
    s.max_response_error = std::max(s.max_response_error, e.max_response_error);
    s.culled_pairs += e.culled_pairs;
    s.narrow_phase_pairs += e.narrow_phase_pairs;
  }
  return s;
}

double VecEnv::terrain_height(int env, double x, double y) const {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  return impl_->task(env).terrain().height(x, y);
}

Eigen::Vector3d VecEnv::terrain_normal(int env, double x, double y) const {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  return impl_->task(env).terrain().normal(x, y);
}

double VecEnv::model_mass() const noexcept { return impl_->model.total_mass; }

std::vector<std::string> VecEnv::body_names() const {
  std::vector<std::string> names;
  names.reserve(impl_->model.bodies.size());
  for (const auto& b : impl_->model.bodies) names.push_back(b.name);
  return names;
}

double VecEnv::physics_seconds() const noexcept {
  double t = 0;
  for (const auto& task : impl_->tasks) t += task->physics_seconds();
  return t;
}
double VecEnv::signals_seconds() const noexcept {
  double t = 0;
  for (const auto& task : impl_->tasks) t += task->signals_seconds();
  return t;
}
void VecEnv::set_timing(bool on) { impl_->task_model->timing = on; }

void VecEnv::debug_poke_joint_velocity(int env, int joint, double value) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs() && joint >= 0 && joint < kNumJoints, "env =", env, "joint =", joint);
  impl_->task(env).world().set_joint_velocity(joint, value);
}

}  // namespace g1sim
