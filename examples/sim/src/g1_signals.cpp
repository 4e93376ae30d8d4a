// g1_signals.cpp — the G1 task's read side: contact accumulation into support sites, signal
// extraction from the physics interface, the fall rule, and the delayed, noisy observation.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "g1_task.hpp"

namespace g1sim::detail {

void G1Task::accumulate_contacts() {
  const auto& points = world_->contacts();
  sig_.num_contact_points = static_cast<int>(points.size());
  bool have_torso_pose = false;
  Eigen::Isometry3d X_LW_torso = Eigen::Isometry3d::Identity();
  for (const ContactPoint& c : points) {
    const auto ub = static_cast<std::size_t>(c.body);
    force_acc_[ub] += c.f_W;
    contact_[ub] = true;
    if (c.body == M_.torso_body) {
      if (!have_torso_pose) {
        X_LW_torso = world_->link_pose(c.body).inverse();
        have_torso_pose = true;
      }
      const int which = (X_LW_torso * c.p_W).z() > M_.head_split_z ? 1 : 0;
      head_torso_force_[static_cast<std::size_t>(which)] += c.f_W;
      head_torso_contact_[static_cast<std::size_t>(which)] = true;
    }
  }
}

void G1Task::extract() {
  EnvSignals& s = sig_;
  world_->joint_state(s.q, s.qd);
  world_->read_bodies(bodies_);
  const BodyStates& Bs = bodies_;
  double mass = 0;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero(), mv = Eigen::Vector3d::Zero();
  for (std::size_t b = 0; b < static_cast<std::size_t>(kNumBodies); ++b) {
    mass += Bs.mass[b];
    mc += Bs.mass[b] * Bs.p_WM[b];
    mv += Bs.mass[b] * Bs.v_WM[b];
  }
  s.mass = mass;
  s.p_WC = mc / mass;
  s.v_WC = mv / mass;
  // Velocity of a point p_W fixed to body b.
  auto point_vel = [&](int b, const Eigen::Vector3d& p_W) {
    const auto ub = static_cast<std::size_t>(b);
    return Eigen::Vector3d(Bs.v_WM[ub] + Bs.w_WL[ub].cross(p_W - Bs.p_WM[ub]));
  };
  const Eigen::Isometry3d& X_WB = Bs.X_WL[0];
  const Eigen::Matrix3d R_WB = X_WB.linear();
  s.p_WB = X_WB.translation();
  s.quat_WB = Eigen::Quaterniond(R_WB).normalized();
  s.R_WB = R_WB;
  s.w_WR = Bs.w_WL[0];
  s.v_WR = point_vel(0, s.p_WB);
  s.w_b = R_WB.transpose() * s.w_WR;
  s.g_b = R_WB.transpose() * Eigen::Vector3d(0, 0, -1);
  s.g_W = Eigen::Vector3d(0, 0, -9.81);

  auto point = [&](const std::pair<int, Eigen::Vector3d>& bp) {
    return Eigen::Vector3d(Bs.X_WL[static_cast<std::size_t>(bp.first)] * bp.second);
  };
  for (int k = 0; k < kNumKeyBodies; ++k) s.p_WK[static_cast<std::size_t>(k)] = point(M_.keys[static_cast<std::size_t>(k)]);
  s.num_sites = kNumSites;
  for (int k = 0; k < kNumSites; ++k) s.p_WS[static_cast<std::size_t>(k)] = point(M_.sites[static_cast<std::size_t>(k)]);
  const int foot_body[2] = {M_.left_foot_body, M_.right_foot_body};
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector3d p = Bs.X_WL[static_cast<std::size_t>(foot_body[f])].translation();
    s.v_WF[static_cast<std::size_t>(f)] = point_vel(foot_body[f], p);
  }
  s.knee[0] = s.q[3];
  s.knee[1] = s.q[9];

  // Terrain-relative quantities.
  s.n_W = terrain_.local_normal(s.p_WK[static_cast<std::size_t>(KeyBody::kLeftFoot)],
                                s.p_WK[static_cast<std::size_t>(KeyBody::kRightFoot)]);
  s.terrain_height_under_base = terrain_.height(s.p_WB.x(), s.p_WB.y());
  s.h = (s.p_WB.z() - s.terrain_height_under_base) * s.n_W.z();
  s.o = s.n_W.dot(R_WB.col(2));
  s.num_corners = 8;
  for (int c = 0; c < 8; ++c) {
    const auto uc = static_cast<std::size_t>(c);
    const double r = M_.corner_sphere_radius[uc];
    double gap = 0;
    if (r > 0) {  // the corner's sphere: its point nearest the terrain, and its clearance
      const Eigen::Vector3d center = Bs.X_WL[static_cast<std::size_t>(M_.corners[uc].first)] * M_.corner_sphere_center[uc];
      s.p_WFc[uc] = center - r * s.n_W;
      gap = (center.z() - terrain_.height(center.x(), center.y())) * s.n_W.z() - r;
    } else {
      s.p_WFc[uc] = point(M_.corners[uc]);
      gap = (s.p_WFc[uc].z() - terrain_.height(s.p_WFc[uc].x(), s.p_WFc[uc].y())) * s.n_W.z();
    }
    s.corner_active[uc] = gap < 0.004 && contact_[static_cast<std::size_t>(foot_body[c / 4])];
  }
  // Contact forces averaged over the substeps of the control step.
  const double inv = s.step == 0 && s.t == 0 ? 0.0 : 1.0 / M_.cfg.decimation;
  for (auto& f : s.f_WS) f.setZero();
  s.site_contact.fill(false);
  s.num_undesired_contacts = 0;
  s.undesired_contact_mask = 0;
  s.contact_mask = 0;
  constexpr auto kTorso = static_cast<std::size_t>(Site::kTorso), kHead = static_cast<std::size_t>(Site::kHead);
  for (int b = 0; b < kNumBodies; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    if (contact_[ub]) s.contact_mask |= 1u << b;
    if (contact_[ub] && !M_.desired_contact[ub]) {
      ++s.num_undesired_contacts;
      s.undesired_contact_mask |= 1u << b;
    }
    const int site = M_.site_of_body[ub];
    if (site < 0) continue;
    if (b == M_.torso_body) {
      s.f_WS[kTorso] += head_torso_force_[0] * inv;
      s.f_WS[kHead] += head_torso_force_[1] * inv;
      s.site_contact[kTorso] = s.site_contact[kTorso] || head_torso_contact_[0];
      s.site_contact[kHead] = s.site_contact[kHead] || head_torso_contact_[1];
    } else {
      s.f_WS[static_cast<std::size_t>(site)] += force_acc_[ub] * inv;
      s.site_contact[static_cast<std::size_t>(site)] = s.site_contact[static_cast<std::size_t>(site)] || contact_[ub];
    }
  }
  s.timed_out = s.t >= M_.cfg.episode_seconds - 1e-9;
  // The library's fall rule (the one TrialTracker applies): NaN counts as fallen.
  s.fallen = M_.fall_rule.has_fallen(s.h, s.o);
}

void G1Task::make_frame(std::array<float, kFrameDim>& f) const {
  const EnvSignals& s = sig_;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    f[static_cast<std::size_t>(kObsQ + j)] = static_cast<float>(s.q[uj] - M_.q_default[uj]);
    f[static_cast<std::size_t>(kObsQd + j)] = static_cast<float>(s.qd[uj]);
    f[static_cast<std::size_t>(kObsPrevAction + j)] = static_cast<float>(s.action[uj]);
  }
  for (int i = 0; i < 3; ++i) {
    f[static_cast<std::size_t>(kObsGb + i)] = static_cast<float>(s.g_b[i]);
    f[static_cast<std::size_t>(kObsWb + i)] = static_cast<float>(s.w_b[i]);
    f[static_cast<std::size_t>(kObsCommand + i)] = static_cast<float>(s.command[i]);
  }
}

// The clean frame goes into the delay ring; the frame d steps old gets the noise and is pushed to
// the front of the env's observation column (or fills all of it at a reset).
void G1Task::push_observation(float* obs, bool fill) {
  const int ring = static_cast<int>(clean_frames_.size());
  std::array<float, kFrameDim> clean;
  make_frame(clean);
  if (fill) {
    for (auto& fr : clean_frames_) fr = clean;
  } else {
    clean_frames_[static_cast<std::size_t>(sig_.step % ring)] = clean;
  }
  const int d = std::min(sig_.delay_steps, ring - 1);
  std::array<float, kFrameDim> seen = clean_frames_[static_cast<std::size_t>(((sig_.step - d) % ring + ring) % ring)];
  const auto& dr = M_.cfg.dr;
  if (dr.enabled && dr.observation_noise) {
    std::uniform_real_distribution<float> U(-1.f, 1.f);
    auto noise = [&](int off, int n, double scale) {
      for (int i = 0; i < n; ++i) seen[static_cast<std::size_t>(off + i)] += static_cast<float>(scale) * U(rng_);
    };
    noise(kObsQ, kNumJoints, dr.noise_q);
    noise(kObsQd, kNumJoints, dr.noise_qd);
    noise(kObsGb, 3, dr.noise_gb);
    noise(kObsWb, 3, dr.noise_wb);
  }
  if (fill) {
    for (int h = 0; h < kHistory; ++h) std::memcpy(obs + h * kFrameDim, seen.data(), sizeof(float) * kFrameDim);
  } else {
    std::memmove(obs + kFrameDim, obs, sizeof(float) * kFrameDim * (kHistory - 1));
    std::memcpy(obs, seen.data(), sizeof(float) * kFrameDim);
  }
  // The gait clock (a training aid): the controller's own phase, current, without delay or noise.
  sig_.gait_phase = -1;
  const GaitClock& clock = M_.cfg.gait_clock;
  if (!clock.enabled) return;
  float* rows = obs + kObsDim;
  if (gait_clock_running(sig_.command, clock.min_command)) {
    sig_.gait_phase = gait_phase(sig_.t, clock.period);
    const double angle = 2 * M_PI * sig_.gait_phase;
    rows[0] = static_cast<float>(std::sin(angle));
    rows[1] = static_cast<float>(std::cos(angle));
  } else {
    rows[0] = rows[1] = 0.f;
  }
}

}  // namespace g1sim::detail
