// author_clips — writes the default reference clips of examples/data/motions/ (LAFAN1-G1 CSV layout,
// 30 fps) and their manifest: get-ups from prone, supine and side lying, and forward walks.
//
// Get-ups are keyframed (joint angles, root orientation, a support "anchor"), interpolated with
// monotone cubic Hermite splines (joints; no overshoot, so keyframes inside the joint limits keep
// every frame inside) and squad (root orientation). Walks are generated from foot and pelvis
// trajectories by damped-least-squares leg IK. In every frame the root height is set by FK of the
// model so that the lowest collision point touches z = 0.
//
// Usage: author_clips [--urdf PATH] [--out DIR] [--report]
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "motion/clip.hpp"
#include "motion/kinematics.hpp"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Joints = std::array<double, motion::kNumJoints>;

constexpr double kFps = 30.0;

// ---------------------------------------------------------------------------------------------
// Poses
// Motor index bases: left leg 0, right leg 6 (+0 hip pitch, +1 hip roll, +2 hip yaw, +3 knee,
// +4 ankle pitch, +5 ankle roll); waist 12-14 (yaw, roll, pitch); left arm 15, right arm 22
// (+0 shoulder pitch, +1 shoulder roll, +2 shoulder yaw, +3 elbow, +4..6 wrist roll/pitch/yaw).
// Sign conventions of the G1: hip/shoulder pitch < 0 swings the limb forward; knee > 0 flexes;
// ankle pitch < 0 lifts the toes; roll > 0 moves a LEFT limb outward (mirrored on the right).
struct AuthorPose {
  Joints q{};
  AuthorPose& legs(double hip_pitch, double hip_roll_out, double knee, double ankle_pitch) {
    return leg(0, hip_pitch, hip_roll_out, knee, ankle_pitch).leg(1, hip_pitch, hip_roll_out, knee, ankle_pitch);
  }
  AuthorPose& leg(int side, double hip_pitch, double hip_roll_out, double knee, double ankle_pitch,
                  double hip_yaw_out = 0.0, double ankle_roll_in = 0.0) {
    const size_t b = side == 0 ? 0 : 6;
    const double s = side == 0 ? 1.0 : -1.0;
    q[b + 0] = hip_pitch;
    q[b + 1] = s * hip_roll_out;
    q[b + 2] = s * hip_yaw_out;
    q[b + 3] = knee;
    q[b + 4] = ankle_pitch;
    q[b + 5] = -s * ankle_roll_in;
    return *this;
  }
  AuthorPose& arms(double sh_pitch, double sh_roll_out, double elbow) {
    return arm(0, sh_pitch, sh_roll_out, elbow).arm(1, sh_pitch, sh_roll_out, elbow);
  }
  AuthorPose& arm(int side, double sh_pitch, double sh_roll_out, double elbow, double sh_yaw_out = 0.0) {
    const size_t b = side == 0 ? 15 : 22;
    const double s = side == 0 ? 1.0 : -1.0;
    q[b + 0] = sh_pitch;
    q[b + 1] = s * sh_roll_out;
    q[b + 2] = s * sh_yaw_out;
    q[b + 3] = elbow;
    return *this;
  }
  /// The joint-wise blend (1 − w) this + w other.
  [[nodiscard]] AuthorPose mix(const AuthorPose& other, double w) const {
    AuthorPose r;
    for (size_t j = 0; j < q.size(); ++j) r.q[j] = (1 - w) * q[j] + w * other.q[j];
    return r;
  }
  AuthorPose& waist(double yaw, double roll, double pitch) {
    q[12] = yaw;
    q[13] = roll;
    q[14] = pitch;
    return *this;
  }
};

// ---------------------------------------------------------------------------------------------
// Interpolation

// Monotone cubic Hermite (Fritsch-Carlson) slopes; zero slope at both ends (clips start and end at rest).
std::vector<double> author_pchip_slopes(const std::vector<double>& t, const std::vector<double>& y) {
  const size_t n = t.size();
  std::vector<double> d(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    const double d0 = (y[i] - y[i - 1]) / h0, d1 = (y[i + 1] - y[i]) / h1;
    if (d0 * d1 <= 0) continue;
    const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
    d[i] = (w1 + w2) / (w1 / d0 + w2 / d1);
  }
  return d;
}

double author_hermite(double y0, double y1, double d0, double d1, double h, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * h * d0 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * h * d1;
}

Quaterniond author_exp(const Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-12) return Quaterniond(1, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  return Quaterniond(Eigen::AngleAxisd(a, v / a));
}

Vector3d author_log(Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2 * q.vec();
  return (2 * std::atan2(s, q.w()) / s) * q.vec();
}

// Shoemake's squad control points for a key sequence (ends: the key itself → zero end velocity).
std::vector<Quaterniond> author_squad_controls(std::vector<Quaterniond>& keys) {
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].coeffs().dot(keys[i - 1].coeffs()) < 0) keys[i].coeffs() = -keys[i].coeffs();
  std::vector<Quaterniond> s(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    if (i == 0 || i + 1 == keys.size()) {
      s[i] = keys[i];
      continue;
    }
    const Quaterniond inv = keys[i].conjugate();
    const Vector3d a = author_log(inv * keys[i + 1]), b = author_log(inv * keys[i - 1]);
    s[i] = keys[i] * author_exp(-0.25 * (a + b));
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Keyframed clips

/// Which body points stay fixed in the horizontal plane during the interval that starts at a key
/// (the root xy moves to keep them still); kRoot: the root xy follows the keys' xy offsets.
enum class Anchor { kRoot, kHands, kFeet };

/// A static-plausibility condition solved at a key by tilting the root about the horizontal axis
/// across its heading: two contact groups at the same height, or the CoM above the feet.
enum class Balance { kNone, kHandsFeet, kHandsKnees, kComOverFeet };

struct Key {
  double t = 0.0;
  Quaterniond R_WB = Quaterniond::Identity();
  Joints q{};
  Anchor anchor = Anchor::kRoot;
  Balance balance = Balance::kNone;
  Vector2d xy = Vector2d::Zero();  ///< root xy offset, used in kRoot intervals only.
};

Quaterniond author_rot(double yaw, double pitch, double roll_about_spine = 0.0) {
  return Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll_about_spine, Vector3d::UnitZ()));
}

class Author {
 public:
  explicit Author(const motion::Kinematics& kin) : kin_(kin), fk_(kin.make_result()) {
    hand_[0] = kin.require_link("left_wrist_yaw_link");
    hand_[1] = kin.require_link("right_wrist_yaw_link");
    hands_.assign(static_cast<size_t>(kin.num_links()), 0);
    knees_ = feet_ = hands_;
    for (int i = 0; i < kin.num_links(); ++i) {
      const std::string& n = kin.link_name(i);
      if (n.find("wrist") != std::string::npos || n.find("elbow") != std::string::npos) hands_[static_cast<size_t>(i)] = 1;
      if (n.find("knee") != std::string::npos) knees_[static_cast<size_t>(i)] = 1;
    }
    feet_[static_cast<size_t>(kin.left_foot())] = feet_[static_cast<size_t>(kin.right_foot())] = 1;
  }

  // Tilts the key's root about the horizontal axis across its heading until its Balance holds.
  double balance(Key& key) {
    if (key.balance == Balance::kNone) return 0.0;
    const Eigen::Matrix3d R = key.R_WB.toRotationMatrix();
    const auto horiz = [](Vector3d v) { v.z() = 0; return v; };
    Vector3d d = horiz(R.col(0));
    if (d.norm() < 0.3) d = horiz(R.col(2));
    d.normalize();
    const Vector3d axis = Vector3d::UnitZ().cross(d).normalized();
    const Vector3d up = Vector3d::UnitZ();
    const auto f = [&](double delta) {
      const Quaterniond Rd = Quaterniond(Eigen::AngleAxisd(delta, axis)) * key.R_WB;
      kin_.forward(Vector3d::Zero(), Rd, key.q.data(), fk_);
      switch (key.balance) {
        case Balance::kHandsFeet: return kin_.lowest_height(fk_, up, nullptr, &hands_) - kin_.lowest_height(fk_, up, nullptr, &feet_);
        case Balance::kHandsKnees: return kin_.lowest_height(fk_, up, nullptr, &hands_) - kin_.lowest_height(fk_, up, nullptr, &knees_);
        case Balance::kComOverFeet: return d.dot(kin_.com_W(fk_) - 0.5 * (kin_.point_W(fk_, kin_.left_foot(), Vector3d(0.035, 0, 0)) +
                                                                          kin_.point_W(fk_, kin_.right_foot(), Vector3d(0.035, 0, 0))));
        case Balance::kNone: break;
      }
      return 0.0;
    };
    // The sign change nearest to δ = 0 on a grid, refined by bisection.
    double best = 0.0, best_abs = std::abs(f(0.0));
    bool bracketed = false;
    for (int i = 0; i < 50 && !bracketed; ++i) {
      for (double sgn : {1.0, -1.0}) {
        const double a = sgn * 0.02 * i, b = sgn * 0.02 * (i + 1);
        double fa = f(a), fb = f(b);
        if (std::abs(fb) < best_abs) { best_abs = std::abs(fb); best = b; }
        if (fa * fb > 0) continue;
        double lo = a, hi = b;
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi), fm = f(mid);
          if ((fm > 0) == (fa > 0)) { lo = mid; fa = fm; } else { hi = mid; }
        }
        best = 0.5 * (lo + hi);
        bracketed = true;
        break;
      }
    }
    if (!bracketed) std::fprintf(stderr, "author_clips: balance not bracketed at t=%.2f (|f| %.3f)\n", key.t, best_abs);
    key.R_WB = Quaterniond(Eigen::AngleAxisd(best, axis)) * key.R_WB;
    return best;
  }

  // The horizontal position of an anchor's points (their centroid) for the current fk_.
  Vector2d anchor_xy(Anchor a) {
    Vector3d c = Vector3d::Zero();
    switch (a) {
      case Anchor::kRoot: return fk_.X_WL[0].translation().head<2>();
      case Anchor::kHands:
        for (int s = 0; s < 2; ++s) c += motion::Kinematics::point_W(fk_, hand_[s], Vector3d(0.095, 0, 0));
        break;
      case Anchor::kFeet:
        for (int s = 0; s < 2; ++s)
          c += motion::Kinematics::point_W(fk_, s == 0 ? kin_.left_foot() : kin_.right_foot(), Vector3d(0.035, 0, -0.035));
        break;
    }
    return 0.5 * c.head<2>();
  }

  // Puts the body on the ground: root z such that the lowest point is at z = 0.
  double ground(const Vector2d& xy, const Quaterniond& R, const Joints& q) {
    kin_.forward(Vector3d(xy.x(), xy.y(), 0.0), R, q.data(), fk_);
    const double h = kin_.lowest_height(fk_, Vector3d::UnitZ());
    kin_.forward(Vector3d(xy.x(), xy.y(), -h), R, q.data(), fk_);
    return -h;
  }

  motion::MotionClip render(const std::string& name, std::vector<Key> keys) {
    const size_t n = keys.size();
    for (Key& k : keys) balance(k);
    std::vector<double> t(n);
    for (size_t i = 0; i < n; ++i) t[i] = keys[i].t;
    std::array<std::vector<double>, motion::kNumJoints> slopes;
    for (int j = 0; j < motion::kNumJoints; ++j) {
      std::vector<double> y(n);
      for (size_t i = 0; i < n; ++i) {
        const double lo = kin_.q_lower()[static_cast<size_t>(j)], hi = kin_.q_upper()[static_cast<size_t>(j)];
        keys[i].q[static_cast<size_t>(j)] = std::clamp(keys[i].q[static_cast<size_t>(j)], lo + 0.01, hi - 0.01);
        y[i] = keys[i].q[static_cast<size_t>(j)];
      }
      slopes[static_cast<size_t>(j)] = author_pchip_slopes(t, y);
    }
    std::vector<Quaterniond> R(n);
    for (size_t i = 0; i < n; ++i) R[i] = keys[i].R_WB;
    const std::vector<Quaterniond> S = author_squad_controls(R);

    const int frames = static_cast<int>(std::lround(t.back() * kFps)) + 1;
    motion::MotionClip clip;
    clip.name = name;
    clip.fps = kFps;
    clip.resize(frames);
    Vector2d root_xy = keys[0].xy;
    size_t interval = n;  // none yet
    Vector2d ref = Vector2d::Zero();
    for (int k = 0; k < frames; ++k) {
      const double tk = std::min(k / kFps, t.back());
      size_t i = 0;
      while (i + 2 < n && tk >= t[i + 1]) ++i;
      const double h = t[i + 1] - t[i];
      const double u = std::clamp((tk - t[i]) / h, 0.0, 1.0);
      Joints q{};
      for (size_t j = 0; j < q.size(); ++j)
        q[j] = author_hermite(keys[i].q[j], keys[i + 1].q[j], slopes[j][i], slopes[j][i + 1], h, u);
      const Quaterniond Rk =
          R[i].slerp(u, R[i + 1]).slerp(2 * u * (1 - u), S[i].slerp(u, S[i + 1])).normalized();
      const Anchor a = keys[i].anchor;
      kin_.forward(Vector3d(root_xy.x(), root_xy.y(), 0.0), Rk, q.data(), fk_);
      if (i != interval) {
        interval = i;
        ref = a == Anchor::kRoot ? Vector2d(root_xy - keys[i].xy) : anchor_xy(a);
      }
      if (a == Anchor::kRoot) {
        const Vector2d off = keys[i].xy + (3 * u * u - 2 * u * u * u) * (keys[i + 1].xy - keys[i].xy);
        root_xy = ref + off;
      } else {
        root_xy += ref - anchor_xy(a);
      }
      const double z = ground(root_xy, Rk, q);
      clip.p_WR.col(k) = Vector3d(root_xy.x(), root_xy.y(), z);
      Eigen::Vector4d c = Rk.coeffs();
      if (k > 0 && c.dot(clip.quat_WR.col(k - 1)) < 0) c = -c;
      clip.quat_WR.col(k) = c;
      for (int j = 0; j < motion::kNumJoints; ++j) clip.q(j, k) = q[static_cast<size_t>(j)];
    }
    return clip;
  }

  // ---------------------------------------------------------------------------------------------
  // Walking by leg IK.

  struct WalkParams {
    double vx = 0.4;             ///< steady forward speed in the heading frame [m/s].
    double vy = 0.0;             ///< steady lateral speed [m/s].
    double yaw_rate = 0.0;       ///< steady turning rate [rad/s].
    double step_time = 0.5;      ///< one step (half a gait cycle) [s].
    double double_support = 0.2; ///< fraction of a step with both feet down.
    int steps = 12;
    double pelvis_z = 0.74;      ///< pelvis height while walking [m].
    double foot_y = 0.12;        ///< lateral foot placement [m].
    double lift = 0.06;          ///< swing-foot clearance [m].
    double sway = 0.025;         ///< lateral pelvis sway amplitude [m].
    double stand = 0.6;          ///< standing time before and after [s].
  };

  // Solves the 6 joints of leg `side` so that the sole centre is at p_target with a level foot of
  // heading `yaw`.
  double leg_ik(int side, const Vector3d& p_root, const Quaterniond& R_root, Joints& q, const Vector3d& p_target,
                double yaw) {
    const int foot = side == 0 ? kin_.left_foot() : kin_.right_foot();
    const size_t b = side == 0 ? 0 : 6;
    const Vector3d sole(0.035, 0, -0.035);
    const Quaterniond R_target(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
    const auto error = [&](const Joints& qq) {
      kin_.forward(p_root, R_root, qq.data(), fk_);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = p_target - motion::Kinematics::point_W(fk_, foot, sole);
      e.tail<3>() = author_log(R_target * Quaterniond(fk_.X_WL[static_cast<size_t>(foot)].linear()).conjugate());
      return e;
    };
    double res = 0.0;
    for (int it = 0; it < 50; ++it) {
      const Eigen::Matrix<double, 6, 1> e = error(q);
      res = e.norm();
      if (res < 1e-7) break;
      Eigen::Matrix<double, 6, 6> J;
      for (int c = 0; c < 6; ++c) {
        Joints qp = q;
        qp[b + static_cast<size_t>(c)] += 1e-6;
        J.col(c) = -(error(qp) - e) / 1e-6;  // d(position, rotation)/dq
      }
      const Eigen::Matrix<double, 6, 6> A = J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
      const Eigen::Matrix<double, 6, 1> dq = J.transpose() * A.ldlt().solve(e);
      for (int c = 0; c < 6; ++c) {
        const size_t j = b + static_cast<size_t>(c);
        q[j] = std::clamp(q[j] + dq[c], kin_.q_lower()[j] + 0.01, kin_.q_upper()[j] - 0.01);
      }
    }
    return res;
  }

  motion::MotionClip walk(const std::string& name, const WalkParams& w) {
    const double t_walk0 = w.stand, t_walk1 = w.stand + w.steps * w.step_time;
    const double total = t_walk1 + w.stand;
    const double ramp = 2 * w.step_time;
    const auto smooth = [](double x) {
      x = std::clamp(x, 0.0, 1.0);
      return x * x * (3 - 2 * x);
    };
    const auto gain_of = [&](double t) { return smooth((t - t_walk0) / ramp) * smooth((t_walk1 - t) / ramp); };
    // Pelvis (x, y, heading ψ) by integrating the commanded twist on a fine grid.
    const double dt = 1e-3;
    const size_t n_grid = static_cast<size_t>(std::ceil(total / dt)) + 2;
    std::vector<Vector3d> st(n_grid, Vector3d::Zero());
    for (size_t i = 1; i < n_grid; ++i) {
      const double g = gain_of((static_cast<double>(i) - 0.5) * dt);
      const double psi = st[i - 1].z() + 0.5 * dt * g * w.yaw_rate;  // midpoint heading
      const Vector2d v = Eigen::Rotation2Dd(psi) * Vector2d(w.vx, w.vy) * g;
      st[i] = st[i - 1] + dt * Vector3d(v.x(), v.y(), g * w.yaw_rate);
    }
    const auto state = [&](double t) -> Vector3d {
      const double s = std::clamp(t, 0.0, total) / dt;
      const size_t i = std::min(n_grid - 2, static_cast<size_t>(s));
      return st[i] + (s - static_cast<double>(i)) * (st[i + 1] - st[i]);
    };
    const auto offset = [&](const Vector3d& x, int side) {
      const Vector2d o = Eigen::Rotation2Dd(x.z()) * Vector2d(0.0, side == 0 ? w.foot_y : -w.foot_y);
      return Vector3d(x.x() + o.x(), x.y() + o.y(), x.z());  // (x, y, yaw) of a foot
    };
    const double t_swing = w.step_time * (1 - w.double_support);
    const double t_stance_mid = w.step_time - 0.5 * t_swing;  // touchdown → mid-stance
    // Footholds: a foot lands beside the pelvis of its next mid-stance. Step n swings the left foot if n is even.
    std::array<std::vector<std::pair<double, Vector3d>>, 2> holds;  // (lift-off time, landing (x, y, yaw))
    for (int n = 0; n < w.steps; ++n) {
      const double lift = t_walk0 + n * w.step_time;
      holds[static_cast<size_t>(n % 2)].emplace_back(lift, offset(state(lift + t_swing + t_stance_mid), n % 2));
    }
    // Foot (x, y, yaw) and swing height at time t.
    const auto foot_pose = [&](int s, double t, double& z) {
      Vector3d f = offset(state(0.0), s);
      z = 0.0;
      for (const auto& [lift, land] : holds[static_cast<size_t>(s)]) {
        if (t <= lift) break;
        const double u = (t - lift) / t_swing;
        if (u >= 1) {
          f = land;
          continue;
        }
        f = f + (land - f) * smooth(u);
        z = w.lift * std::sin(M_PI * u);
        break;
      }
      return f;
    };

    const int frames = static_cast<int>(std::lround(total * kFps)) + 1;
    motion::MotionClip clip;
    clip.name = name;
    clip.fps = kFps;
    clip.resize(frames);
    AuthorPose start;
    start.legs(-0.3, 0.0, 0.6, -0.3).arms(0.2, 0.2, 1.2);
    Joints q = start.q;
    double worst = 0.0;
    const double half_stride = std::max(0.05, 0.5 * std::hypot(w.vx, w.vy) * w.step_time);
    const double arm_amp = 0.35 * std::min(1.0, std::abs(w.vx) / 0.4);
    for (int k = 0; k < frames; ++k) {
      const double t = k / kFps;
      const double gain = gain_of(t);
      const double phase = M_PI * (t - t_walk0) / w.step_time;
      const Vector3d x = state(t);
      const Vector2d sway = Eigen::Rotation2Dd(x.z()) * Vector2d(0.0, -w.sway * gain * std::sin(phase));
      const Vector3d p_root(x.x() + sway.x(), x.y() + sway.y(), w.pelvis_z);
      const double wiggle = 0.04 * gain * std::sin(phase);  // pelvis yaws toward the swing leg
      const Quaterniond R_root(Eigen::AngleAxisd(x.z() + wiggle, Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.03 * gain, Vector3d::UnitY()));
      const Vector2d heading(std::cos(x.z()), std::sin(x.z()));
      // Arms counter-swing: an arm swings back while its own leg is forward.
      for (int s = 0; s < 2; ++s) {
        double z = 0.0;
        const Vector3d f = foot_pose(s, t, z);
        const double forward = std::clamp(heading.dot(f.head<2>() - p_root.head<2>()) / half_stride, -1.0, 1.0);
        const size_t a = s == 0 ? 15 : 22;
        q[a + 0] = 0.2 + arm_amp * forward;
        q[a + 1] = (s == 0 ? 1 : -1) * 0.2;
        q[a + 3] = 1.2 - 0.15 * forward;
      }
      q[12] = -0.5 * wiggle;  // waist yaw keeps the torso facing the heading
      for (int s = 0; s < 2; ++s) {
        double z = 0.0;
        const Vector3d f = foot_pose(s, t, z);
        worst = std::max(worst, leg_ik(s, p_root, R_root, q, Vector3d(f.x(), f.y(), z), f.z()));
      }
      kin_.forward(p_root, R_root, q.data(), fk_);
      const double h = kin_.lowest_height(fk_, Vector3d::UnitZ());
      clip.p_WR.col(k) = p_root - Vector3d(0, 0, h);
      Eigen::Vector4d c = R_root.coeffs();
      if (k > 0 && c.dot(clip.quat_WR.col(k - 1)) < 0) c = -c;
      clip.quat_WR.col(k) = c;
      for (int j = 0; j < motion::kNumJoints; ++j) clip.q(j, k) = q[static_cast<size_t>(j)];
    }
    if (worst > 1e-4) std::fprintf(stderr, "author_clips: %s: leg IK residual up to %.2e\n", name.c_str(), worst);
    return clip;
  }

  const motion::Kinematics& kin() const { return kin_; }
  motion::FkResult& fk() { return fk_; }

 private:
  const motion::Kinematics& kin_;
  motion::FkResult fk_;
  std::array<int, 2> hand_{};
  std::vector<char> hands_, knees_, feet_;
};

// ---------------------------------------------------------------------------------------------
// Get-up keyframes. Orientation: R = Rz(yaw) Ry(pitch) Rz(spin); prone = pitch +π/2 (chest down,
// head toward +x after yaw 0), supine = pitch −π/2, side lying = spin ±π/2 about the spine.

// From prone (lying face down, arms along the body) to standing; times from t0, heading `yaw`.
void author_prone_to_stand(std::vector<Key>& keys, double t0, double yaw) {
  const double h = M_PI / 2;
  auto add = [&](double dt, double pitch, const AuthorPose& p, Anchor a, Balance b = Balance::kNone) {
    Key k;
    k.balance = b;
    k.t = t0 + dt;
    k.R_WB = author_rot(yaw, pitch);
    k.q = p.q;
    k.anchor = a;
    if (!keys.empty()) k.xy = keys.back().xy;
    keys.push_back(k);
  };
  AuthorPose lying, elbows, hands, push, crouch, squat, half, stand;
  lying.legs(0.0, 0.05, 0.05, 0.0).arms(0.0, 0.15, 1.4);
  elbows.legs(0.0, 0.05, 0.05, 0.1).arms(0.5, 0.7, 0.3);             // elbows bend up and out
  hands.legs(0.0, 0.08, 0.1, 0.2).arms(0.5, 0.35, -0.5);             // palms under the shoulders
  push.legs(-0.5, 0.1, 1.0, 0.3).arms(-0.6, 0.25, 0.6).waist(0, 0, 0.2);    // push up, knees draw in
  crouch.legs(-2.0, 0.25, 2.3, -0.2).arms(-1.4, 0.2, 1.4).waist(0, 0, 0.3);  // feet under the hips, hands down
  squat.legs(-1.9, 0.2, 2.2, -0.75).arms(-1.0, 0.2, 1.2).waist(0, 0, 0.2);   // hands lifted, weight on the feet
  half.legs(-1.0, 0.1, 1.35, -0.55).arms(-0.4, 0.2, 1.2).waist(0, 0, 0.1);
  stand.legs(-0.1, 0.0, 0.3, -0.2).arms(0.2, 0.2, 1.2);
  add(0.0, h, lying, Anchor::kRoot);
  add(0.5, h, lying, Anchor::kRoot);
  add(0.9, h, elbows, Anchor::kRoot);
  add(1.3, h, hands, Anchor::kHands, Balance::kHandsFeet);
  add(2.2, h - 0.45, push, Anchor::kHands, Balance::kHandsKnees);
  add(2.7, h - 0.52, push.mix(crouch, 0.5), Anchor::kHands, Balance::kHandsFeet);
  add(3.2, h - 0.6, crouch, Anchor::kFeet, Balance::kHandsFeet);
  add(4.1, 0.75, squat, Anchor::kFeet, Balance::kComOverFeet);
  add(5.0, 0.35, half, Anchor::kFeet, Balance::kComOverFeet);
  add(5.9, 0.0, stand, Anchor::kFeet, Balance::kComOverFeet);
  add(6.6, 0.0, stand, Anchor::kFeet, Balance::kComOverFeet);
}

struct AuthoredGetup {
  motion::MotionClip clip;
  double squat_time = 0.0;  ///< end of the recovery phase (hands leave the ground).
  double crouch_time = 0.0; ///< start of the transition phase.
};

AuthoredGetup author_getup(Author& au, const std::string& name, const std::string& start) {
  std::vector<Key> keys;
  double t = 0.0, yaw = 0.0;
  AuthorPose lying;
  lying.legs(0.0, 0.05, 0.05, 0.0).arms(0.0, 0.15, 1.4);
  const auto key = [&](double tt, const Quaterniond& R, const AuthorPose& p, Vector2d xy = Vector2d::Zero()) {
    Key k;
    k.t = tt;
    k.R_WB = R;
    k.q = p.q;
    k.xy = xy;
    keys.push_back(k);
  };
  if (start == "supine") {
    // Face up; roll over the left shoulder onto the chest, then the prone get-up (heading π).
    // A log roll over the right shoulder: arms stay along the body, the top leg leads.
    AuthorPose tuck, side, spread;
    tuck.legs(-0.2, 0.1, 0.4, 0.1).arm(0, -0.3, 0.1, 1.3).arm(1, 0.0, 0.05, 1.4);
    side.leg(0, -0.6, 0.1, 0.8, 0.1).leg(1, -0.2, 0.05, 0.3, 0.1).arm(0, -0.4, 0.05, 1.3).arm(1, 0.0, 0.0, 1.4);
    spread = lying;
    key(0.0, author_rot(0, -M_PI / 2), lying);
    key(0.5, author_rot(0, -M_PI / 2), lying);
    key(1.2, author_rot(0, -M_PI / 2, -0.5), tuck, Vector2d(0, 0.03));
    key(2.0, author_rot(0, -M_PI / 2, -M_PI / 2), side, Vector2d(0, 0.12));
    key(2.8, author_rot(0, -M_PI / 2, -M_PI), spread, Vector2d(0, 0.25));
    t = 2.8;
    yaw = M_PI;
  } else if (start == "side") {
    // Lying on the left side, head toward +y; roll forward onto the chest (heading π/2).
    // Curled on the left side, arms along the body; roll forward onto the chest.
    AuthorPose curl, spread;
    curl.leg(0, -0.5, 0.05, 0.8, 0.1).leg(1, -0.3, 0.1, 0.5, 0.1).arm(0, 0.0, 0.0, 1.4).arm(1, -0.4, 0.1, 1.3);
    spread = lying;
    key(0.0, Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitX())), curl);
    key(0.5, Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Vector3d::UnitX())), curl);
    key(1.4, author_rot(M_PI / 2, M_PI / 2), spread, Vector2d(0.1, 0));
    t = 1.4;
    yaw = M_PI / 2;
  }
  const size_t n0 = keys.size();
  std::vector<Key> prone;
  author_prone_to_stand(prone, t, yaw);
  for (size_t i = 0; i < prone.size(); ++i) {
    if (n0 > 0 && i == 0) continue;  // the roll's last key is the prone lying pose
    if (n0 > 0) prone[i].xy = keys.back().xy;
    keys.push_back(prone[i]);
  }
  if (n0 > 0) keys[n0 - 1].anchor = Anchor::kRoot;
  AuthoredGetup g;
  g.crouch_time = t + 3.2;
  g.squat_time = t + 4.1;
  g.clip = au.render(name, keys);
  return g;
}

void author_report(Author& au, const motion::MotionClip& c) {
  const motion::Kinematics& kin = au.kin();
  double min_low = 1e9, max_low = -1e9, worst_margin = 1e9;
  for (int k = 0; k < c.num_frames(); ++k) {
    Eigen::VectorXd q = c.q.col(k);
    kin.forward(c.p_WR.col(k), c.orientation(k), q.data(), au.fk());
    const double h = kin.lowest_height(au.fk(), Vector3d::UnitZ());
    min_low = std::min(min_low, h);
    max_low = std::max(max_low, h);
    for (int j = 0; j < motion::kNumJoints; ++j)
      worst_margin = std::min({worst_margin, q[j] - kin.q_lower()[static_cast<size_t>(j)], kin.q_upper()[static_cast<size_t>(j)] - q[j]});
  }
  std::printf("%-16s %4d frames %5.2f s  lowest z [%+.4f, %+.4f]  limit margin %.3f  root travel (%.2f, %.2f)\n",
              c.name.c_str(), c.num_frames(), c.duration(), min_low, max_low, worst_margin,
              c.p_WR(0, c.num_frames() - 1) - c.p_WR(0, 0), c.p_WR(1, c.num_frames() - 1) - c.p_WR(1, 0));
}

// Heights of hands, knees, toes and heels at a few instants (to tune keyframes).
void author_contacts(Author& au, const motion::MotionClip& c, double every) {
  const motion::Kinematics& kin = au.kin();
  const int lh = kin.require_link("left_wrist_yaw_link"), lk = kin.require_link("left_knee_link");
  // "knee": the front of the knee joint.
  for (double t = 0; t <= c.duration() + 1e-9; t += every) {
    const int k = std::min(c.num_frames() - 1, static_cast<int>(std::lround(t * c.fps)));
    Eigen::VectorXd q = c.q.col(k);
    kin.forward(c.p_WR.col(k), c.orientation(k), q.data(), au.fk());
    const auto& fk = au.fk();
    const double hand = motion::Kinematics::point_W(fk, lh, Vector3d(0.095, 0, 0)).z();
    const double knee = motion::Kinematics::point_W(fk, lk, Vector3d(0.05, 0, 0)).z();
    const double toe = motion::Kinematics::point_W(fk, kin.left_foot(), Vector3d(0.12, 0, -0.035)).z();
    const double heel = motion::Kinematics::point_W(fk, kin.left_foot(), Vector3d(-0.05, 0, -0.035)).z();
    const Vector3d com = kin.com_W(fk);
    std::printf("  t=%4.1f root z %.3f  hand %.3f knee %.3f toe %.3f heel %.3f  com (%.2f %.2f %.2f) foot x %.2f\n", t,
                c.p_WR(2, k), hand, knee, toe, heel, com.x(), com.y(), com.z(),
                motion::Kinematics::point_W(fk, kin.left_foot(), Vector3d(0.035, 0, 0)).x());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string urdf = UNIRELO_G1_URDF_DEFAULT;
  std::string out = UNIRELO_MOTION_DATA_DIR_DEFAULT;
  bool report = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--urdf" && i + 1 < argc) {
      urdf = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--report") {
      report = true;
    } else {
      std::fprintf(stderr, "usage: %s [--urdf PATH] [--out DIR] [--report]\n", argv[0]);
      return 2;
    }
  }
  try {
    const motion::Kinematics kin = motion::Kinematics::from_urdf_file(urdf);
    Author au(kin);
    std::filesystem::create_directories(out);
    std::string manifest =
        "# Reference motions for the three AMP discriminators (see docs/motions.md).\n"
        "# Written by author_clips (examples/motion/tools/author_clips.cpp) from examples/models/g1/g1_29dof.urdf.\n"
        "#   clip <csv> <recovery|transition|locomotion> <fps> [<first frame> <last frame>]\n"
        "#   branch <frame|seq|gait> <horizon H> <tags...>\n"
        "rate 50\n"
        "branch frame 1 recovery transition\n"
        "branch seq 5 transition recovery\n"
        "branch gait 10 locomotion transition\n\n";
    const auto frame_of = [](double t) { return static_cast<int>(std::lround(t * kFps)); };
    for (const char* start : {"prone", "supine", "side"}) {
      const std::string name = std::string("getup_") + start;
      const AuthoredGetup g = author_getup(au, name, start);
      motion::write_lafan_g1_csv(g.clip, out + "/" + name + ".csv");
      author_report(au, g.clip);
      if (report) author_contacts(au, g.clip, 0.5);
      const int last = g.clip.num_frames() - 1;
      manifest += "clip " + name + ".csv recovery 30 0 " + std::to_string(frame_of(g.squat_time)) + "\n";
      manifest += "clip " + name + ".csv transition 30 " + std::to_string(frame_of(g.crouch_time)) + " " +
                  std::to_string(last) + "\n";
    }
    struct WalkSpec {
      const char* name;
      double vx, vy, yaw_rate;
      int steps;
    };
    for (const WalkSpec& s : {WalkSpec{"walk_slow", 0.25, 0.0, 0.0, 10}, WalkSpec{"walk_fast", 0.45, 0.0, 0.0, 14},
                              WalkSpec{"walk_turn", 0.3, 0.0, 0.35, 14}, WalkSpec{"walk_back", -0.2, 0.0, 0.0, 8},
                              WalkSpec{"walk_side", 0.0, 0.12, 0.0, 8}}) {
      Author::WalkParams w;
      w.vx = s.vx;
      w.vy = s.vy;
      w.yaw_rate = s.yaw_rate;
      w.steps = s.steps;
      const motion::MotionClip c = au.walk(s.name, w);
      motion::write_lafan_g1_csv(c, out + "/" + std::string(s.name) + ".csv");
      author_report(au, c);
      if (report) author_contacts(au, c, 0.5);
      manifest += std::string("clip ") + s.name + ".csv locomotion 30\n";
      // Standing still → first steps is a transition too.
      manifest += std::string("clip ") + s.name + ".csv transition 30 0 " +
                  std::to_string(frame_of(w.stand + 2 * w.step_time)) + "\n";
    }
    std::FILE* f = std::fopen((out + "/manifest.txt").c_str(), "w");
    if (!f) throw std::runtime_error(out + "/manifest.txt: cannot write");
    std::fputs(manifest.c_str(), f);
    std::fclose(f);
    std::printf("wrote %s/manifest.txt\n", out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "author_clips: %s\n", e.what());
    return 1;
  }
  return 0;
}
