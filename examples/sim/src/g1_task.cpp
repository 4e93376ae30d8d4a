// g1_task.cpp — the G1 task over the physics interface: resets with domain randomization, PD
// control, pushes, signal extraction and the observation (docs/simulation.md).
#include "g1_task.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "unirelo/random.hpp"

namespace g1sim::detail {

namespace {

using unirelo::splitmix64;

Eigen::Matrix3d R_WT(unirelo::Terrain xi) { return slope_rotation(xi).toRotationMatrix(); }

}  // namespace

TaskModel::TaskModel(const SimConfig& config, const ModelDesc& m) : cfg(config), model(m) {
  for (int j = 0; j < kNumJoints; ++j) {
    const auto& b = m.bodies[static_cast<std::size_t>(j + 1)];
    const auto uj = static_cast<std::size_t>(j);
    effort[uj] = b.effort;
    const double mid = 0.5 * (b.lower + b.upper), half = 0.5 * (b.upper - b.lower);
    soft_lower[uj] = mid - 0.9 * half;
    soft_upper[uj] = mid + 0.9 * half;
  }
  auto frame = [&](const std::string& name) {
    const auto& f = m.frame(name);
    return std::make_pair(f.body, f.p_L);
  };
  for (int k = 0; k < kNumSites; ++k)
    sites[static_cast<std::size_t>(k)] = frame(std::string("site_") + site_name(static_cast<Site>(k)));
  const char* cn[4] = {"heel_left", "heel_right", "toe_left", "toe_right"};
  for (int c = 0; c < 8; ++c)
    corners[static_cast<std::size_t>(c)] = frame(std::string("site_") + (c < 4 ? "left" : "right") + "_sole_" + cn[c % 4]);
  for (int c = 0; c < 8; ++c) {  // the sphere whose bottom (in the link frame) is the corner's site
    const auto uc = static_cast<std::size_t>(c);
    const auto& [body, p_L] = corners[uc];
    for (const ShapeDesc& sh : m.bodies[static_cast<std::size_t>(body)].shapes) {
      if (sh.kind != ShapeDesc::Kind::kSphere) continue;
      const Eigen::Vector3d center = sh.X_LS.translation();
      if ((center - Eigen::Vector3d(0, 0, sh.dims.x()) - p_L).norm() < 1e-6) {
        corner_sphere_center[uc] = center;
        corner_sphere_radius[uc] = sh.dims.x();
      }
    }
  }
  auto origin = [&](const char* link) { return std::make_pair(m.body_index(link), Eigen::Vector3d(Eigen::Vector3d::Zero())); };
  keys = {origin("left_ankle_roll_link"), origin("right_ankle_roll_link"), origin("left_wrist_yaw_link"),
          origin("right_wrist_yaw_link"),  origin("left_knee_link"),        origin("right_knee_link"),
          origin("left_elbow_link"),       origin("right_elbow_link"),      origin("pelvis"),
          origin("torso_link"),            frame("site_head")};
  left_foot_body = m.body_index("left_ankle_roll_link");
  right_foot_body = m.body_index("right_ankle_roll_link");
  torso_body = m.body_index("torso_link");
  assist_body = m.body_index(cfg.assist_body);
  // Site groups: which bodies' contact forces add up to which site.
  site_of_body.fill(-1);
  auto group = [&](const std::string& link, Site s) { site_of_body[static_cast<std::size_t>(m.body_index(link))] = static_cast<int>(s); };
  for (const bool left : {true, false}) {
    const std::string side = left ? "left_" : "right_";
    group(side + "ankle_roll_link", left ? Site::kLeftFoot : Site::kRightFoot);
    group(side + "ankle_pitch_link", left ? Site::kLeftFoot : Site::kRightFoot);
    group(side + "knee_link", left ? Site::kLeftKnee : Site::kRightKnee);
    for (const char* h : {"wrist_roll_link", "wrist_pitch_link", "wrist_yaw_link"})
      group(side + h, left ? Site::kLeftHand : Site::kRightHand);
    for (const char* h : {"elbow_link", "shoulder_yaw_link", "shoulder_roll_link", "shoulder_pitch_link"})
      group(side + h, left ? Site::kLeftElbow : Site::kRightElbow);
    for (const char* h : {"hip_pitch_link", "hip_roll_link", "hip_yaw_link"}) group(side + h, Site::kPelvis);
  }
  group("pelvis", Site::kPelvis);
  group("waist_yaw_link", Site::kTorso);
  group("waist_roll_link", Site::kTorso);
  group("torso_link", Site::kTorso);
  for (std::size_t b = 0; b < site_of_body.size(); ++b) {
    const int s = site_of_body[b];
    desired_contact[b] = s == static_cast<int>(Site::kLeftFoot) || s == static_cast<int>(Site::kRightFoot) ||
                         s == static_cast<int>(Site::kLeftHand) || s == static_cast<int>(Site::kRightHand);
  }
}

G1Task::G1Task(const TaskModel& model, std::unique_ptr<PhysicsWorld> world, int index)
    : M_(model), world_(std::move(world)), index_(index), terrain_(model.cfg.dr.gravel_amplitude, model.cfg.slope_scale) {
  clean_frames_.resize(static_cast<std::size_t>(std::max(0, M_.cfg.dr.max_delay_steps)) + 1);
  sig_.q_lower = M_.soft_lower;
  sig_.q_upper = M_.soft_upper;
  kp_ = M_.cfg.gains.kp;
  kd_ = M_.cfg.gains.kd;
  rng_.seed(splitmix64(M_.cfg.seed ^ splitmix64(static_cast<std::uint64_t>(index) + 1)));
}

void G1Task::set_gain_scale(double kp_scale, double kd_scale) {
  for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j) {
    kp_[j] = kp_scale * M_.cfg.gains.kp[j];
    kd_[j] = kd_scale * M_.cfg.gains.kd[j];
  }
}

void G1Task::set_terrain(unirelo::Terrain xi, bool regenerate) {
  const bool changed = terrain_.set_kind(xi);
  if (changed) world_->set_terrain(terrain_);
  if (xi == unirelo::Terrain::kGravel && (regenerate || changed)) {
    std::uniform_real_distribution<double> U(-M_.cfg.dr.gravel_amplitude, M_.cfg.dr.gravel_amplitude);
    for (auto& h : terrain_.heights()) h = U(rng_);
    world_->terrain_heights_changed(terrain_);
  }
}

// Lowest point of every collision primitive, measured vertically from the surface. Sphere and
// capsule caps use the terrain's plane normal to find their lowest point.
double G1Task::lowest_clearance() const {
  auto clearance = [&](const Eigen::Vector3d& p) { return p.z() - terrain_.height(p.x(), p.y()); };
  const double nz = terrain_.R_WT()(2, 2);
  double lowest = 1e30;
  for (std::size_t bi = 0; bi < M_.model.bodies.size(); ++bi) {
    if (M_.model.bodies[bi].shapes.empty()) continue;
    const Eigen::Isometry3d X_WLi = world_->link_pose(static_cast<int>(bi));
    for (const auto& s : M_.model.bodies[bi].shapes) {
      const Eigen::Isometry3d X = X_WLi * s.X_LS;
      switch (s.kind) {
        case ShapeDesc::Kind::kSphere: lowest = std::min(lowest, clearance(X.translation()) - s.dims.x() / nz); break;
        case ShapeDesc::Kind::kCapsule:
          for (double sgn : {-1.0, 1.0})
            lowest = std::min(lowest, clearance(X * Eigen::Vector3d(0, 0, sgn * s.dims.y())) - s.dims.x() / nz);
          break;
        case ShapeDesc::Kind::kBox:
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3d corner((c & 1 ? 1 : -1) * s.dims.x(), (c & 2 ? 1 : -1) * s.dims.y(),
                                         (c & 4 ? 1 : -1) * s.dims.z());
            lowest = std::min(lowest, clearance(X * corner));
          }
          break;
      }
    }
  }
  return lowest;
}

// Poses the robot (joints at rest) and shifts it vertically so its lowest point is 0.5 mm + lift
// above the surface; v_WM0 is the pelvis COM velocity.
void G1Task::place(const JointArray& q, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& v_WM0,
                   const Eigen::Vector3d& w, double lift) {
  world_->set_joint_state(q, JointArray{});
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = R_WB;
  X_WB.translation() = Eigen::Vector3d(0, 0, 1.5);
  world_->set_base_pose(X_WB);
  X_WB.translation().z() += -lowest_clearance() + 0.0005 + lift;
  world_->set_base_pose(X_WB);
  world_->set_base_velocity(v_WM0, w);
  world_->clear_contacts();
}

// Sets the exact state x; the pelvis origin velocity becomes the pelvis COM velocity
// v_WM0 = v_WB + w × (p_WM0 − p_WB) the physics interface takes.
void G1Task::set_state(const RobotState& x, bool place_on_ground) {
  world_->set_joint_state(x.q, x.qd);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = x.quat_WB.normalized().toRotationMatrix();
  X_WB.translation() = x.p_WB;
  world_->set_base_pose(X_WB);
  if (place_on_ground) {
    X_WB.translation().z() += -lowest_clearance() + 0.0005;
    world_->set_base_pose(X_WB);
  }
  const Eigen::Vector3d p_WM0 = X_WB * M_.model.bodies[0].com;
  world_->set_base_velocity(Eigen::Vector3d(x.v_WB + x.w_WB.cross(p_WM0 - X_WB.translation())), x.w_WB);
  world_->clear_contacts();
}

void G1Task::reset(const ResetSpec& spec, const Pose& pose, float* obs) {
  const auto& dr = M_.cfg.dr;
  const bool on = dr.enabled;
  if (spec.standalone)  // the episode's own stream: no env index, no reset count
    rng_.seed(splitmix64(M_.cfg.seed ^ splitmix64(spec.seed ^ 0x5374616e64616c6eULL)));
  else
    rng_.seed(splitmix64(M_.cfg.seed ^ splitmix64(static_cast<std::uint64_t>(index_) * 0x100000001b3ULL +
                                                  splitmix64(spec.seed + (spec.seed == 0 ? reset_count_ : 0)))));
  ++reset_count_;
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  auto U = [&](const std::array<double, 2>& r) { return r[0] + (r[1] - r[0]) * U01(rng_); };

  set_terrain(spec.terrain, on && dr.randomize_gravel);
  double friction = 1.0;
  if (spec.terrain == unirelo::Terrain::kGravel)
    friction = on ? U(dr.gravel_friction) : 0.5 * (dr.gravel_friction[0] + dr.gravel_friction[1]);
  else if (on && dr.randomize_friction)
    friction = U(dr.friction);
  world_->set_friction(friction);

  // Masses: scale each body (mass and inertia together), optional payload on the pelvis.
  for (std::size_t bi = 0; bi < M_.model.bodies.size(); ++bi) {
    const double s = on && dr.randomize_mass ? U(dr.mass_scale) : 1.0;
    double m = M_.model.bodies[bi].mass * s;
    double k = s;
    if (bi == 0 && on && dr.randomize_base_mass) {
      const double add = U(dr.added_base_mass);
      k = s * (m + add) / m;
      m += add;
    }
    world_->set_body_mass(static_cast<int>(bi), m, k);
  }
  for (auto& d : damping_) d = on && dr.randomize_damping ? U(dr.joint_damping) : 0.0;
  sig_.delay_steps = on && dr.delay && dr.max_delay_steps > 0
                         ? static_cast<int>(std::floor(U01(rng_) * (dr.max_delay_steps + 1 - 1e-9)))
                         : 0;
  next_push_ = on && dr.pushes ? -std::log(1.0 - U01(rng_)) * dr.push_interval_s : 1e30;

  const Eigen::Matrix3d R_yaw_T = terrain_.R_WT() * Eigen::AngleAxisd(spec.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (pose.state) {
    set_state(*pose.state, pose.place_on_ground);
    sig_.q_target = pose.state->q;
  } else if (pose.psi) {
    // Template: re-expressed relative to the target terrain's frame (its capture velocities are
    // applied at the pelvis COM).
    const FallenTemplate& psi = *pose.psi;
    const Eigen::Matrix3d R_T0W = R_WT(psi.made_on).transpose();
    const Eigen::Matrix3d R = R_yaw_T * R_T0W * psi.quat_WB.normalized().toRotationMatrix();
    place(psi.q, R, R_yaw_T * R_T0W * psi.v0, R_yaw_T * R_T0W * psi.w0, pose.lift);
    sig_.q_target = psi.q;
  } else {
    const JointArray q = standing_pose(terrain_.slope_angle(), spec.yaw);
    place(q, Eigen::AngleAxisd(spec.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d::Zero(),
          Eigen::Vector3d::Zero(), pose.lift);
    sig_.q_target = q;
  }
  sig_.action.fill(0);
  sig_.prev_action.fill(0);
  sig_.tau.fill(0);
  sig_.command = spec.command;
  sig_.terrain = spec.terrain;
  sig_.friction = friction;
  sig_.t = 0;
  sig_.step = 0;
  sig_.template_index = pose.state ? -3 : pose.psi ? spec.template_index : -1;
  sig_.blew_up = false;
  clear_accumulators();
  extract();
  push_observation(obs, true);
}

void G1Task::clear_accumulators() {
  for (auto& f : force_acc_) f.setZero();
  for (auto& f : head_torso_force_) f.setZero();
  contact_.fill(false);
  head_torso_contact_.fill(false);
}

template <typename T>
bool G1Task::step(const T* action, const Wrench* assist, float* obs) {
  EnvSignals& s = sig_;
  bool ok = true;
  for (int j = 0; j < kNumJoints; ++j) ok = ok && std::isfinite(static_cast<double>(action[j]));
  if (!ok) return false;
  s.prev_action = s.action;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    s.action[uj] = static_cast<double>(action[j]);
    s.q_target[uj] = M_.q_default[uj] + M_.cfg.action_scale * s.action[uj];
  }
  const auto& dr = M_.cfg.dr;
  if (s.t >= next_push_) {
    std::uniform_real_distribution<double> U(-dr.push_max_vxy, dr.push_max_vxy);
    world_->add_base_velocity(Eigen::Vector3d(U(rng_), U(rng_), 0));
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    next_push_ = s.t - std::log(1.0 - U01(rng_)) * dr.push_interval_s;
  }
  // A zero wrench is dropped, so it is bit for bit the same as none.
  if (assist != nullptr && assist->force_W.isZero(0) && assist->torque_W.isZero(0)) assist = nullptr;
  clear_accumulators();
  using clock = std::chrono::steady_clock;
  const bool timing = M_.timing;
  const auto t0 = timing ? clock::now() : clock::time_point{};
  double t_contacts = 0;
  JointArray q, qd;
  for (int sub = 0; sub < M_.cfg.decimation; ++sub) {
    world_->joint_state(q, qd);
    for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j) {
      double tau = kp_[j] * (s.q_target[j] - q[j]) - kd_[j] * qd[j];
      tau = std::clamp(tau, -M_.effort[j], M_.effort[j]);
      tau -= damping_[j] * qd[j];  // passive joint friction (not part of the motor's effort budget)
      s.tau[j] = tau;
    }
    world_->step(s.tau, assist, M_.assist_body);
    const auto tc = timing ? clock::now() : clock::time_point{};
    accumulate_contacts();
    if (timing) t_contacts += std::chrono::duration<double>(clock::now() - tc).count();
  }
  s.t += M_.cfg.dt * M_.cfg.decimation;
  ++s.step;
  const auto t1 = timing ? clock::now() : clock::time_point{};
  extract();
  push_observation(obs, false);
  if (timing) {
    const auto t2 = clock::now();
    t_phys_ += std::chrono::duration<double>(t1 - t0).count() - t_contacts;
    t_sig_ += std::chrono::duration<double>(t2 - t1).count() + t_contacts;
  }
  // Blow-up: non-finite or runaway state.
  const bool finite = s.p_WB.allFinite() && s.v_WR.allFinite() && s.w_WR.allFinite() &&
                      std::all_of(s.q.begin(), s.q.end(), [](double x) { return std::isfinite(x); }) &&
                      std::all_of(s.qd.begin(), s.qd.end(), [](double x) { return std::isfinite(x); });
  bool joints_ok = true;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j) {
    const auto& b = M_.model.bodies[j + 1];
    if (s.q[j] < b.lower - M_.cfg.blowup_joint_excess || s.q[j] > b.upper + M_.cfg.blowup_joint_excess ||
        std::abs(s.qd[j]) > M_.cfg.blowup_joint_speed)
      joints_ok = false;
  }
  return finite && joints_ok && !world_->diverged() && s.v_WR.norm() < M_.cfg.blowup_speed &&
         s.w_WR.norm() < 4 * M_.cfg.blowup_speed && s.p_WB.cwiseAbs().maxCoeff() < 1e3;
}

template bool G1Task::step<float>(const float*, const Wrench*, float*);
template bool G1Task::step<double>(const double*, const Wrench*, float*);

}  // namespace g1sim::detail
