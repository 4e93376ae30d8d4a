// author_clips — writes the default reference clips of examples/data/motions/ (LAFAN1-G1 CSV layout,
// 30 fps), their manifest and keyposes.txt: get-ups from prone, supine and side lying, and walks.
//
// Get-ups are keyframes solved by whole-body damped-least-squares IK on the model's own kinematics
// (designated contacts on the floor without sliding, no penetration, CoM inside the support hull),
// interpolated with monotone cubic Hermite splines (joints, root position) and squad (root
// orientation) and re-solved frame by frame. Walks are generated from foot and pelvis trajectories
// by damped-least-squares leg IK. In every frame the root height is set by FK of the model so that
// the lowest collision point touches z = 0.
//
// Usage: author_clips [--urdf PATH] [--out DIR] [--walk-height Z] [--stand-height Z] [--walk-bob B]
//                     [--stand-clip] [--report] [--frames]
//        author_clips [--urdf PATH] --check DIR [--frames]
//   --walk-height  pelvis height of the walks and their standing parts [m] (default 0.74);
//   --stand-height pelvis height while standing still (default: the walking height);
//   --walk-bob     pelvis rise over the stance leg and dip in double support while walking [m];
//   --stand-clip   also writes stand.csv (4 s standing still at that height; locomotion + transition);
//   --report  prints the clip check (docs/motions.md) of every clip written;
//   --frames  also prints it frame by frame for the get-ups, and the solved keys;
//   --check   checks the clips already in DIR (and DIR/keyposes.txt if present), writes nothing.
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
#include "motion/clip_check.hpp"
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
// Walking clips

Quaterniond author_rot(double yaw, double pitch, double roll_about_spine = 0.0) {
  return Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                     Eigen::AngleAxisd(roll_about_spine, Vector3d::UnitZ()));
}

class Author {
 public:
  explicit Author(const motion::Kinematics& kin) : kin_(kin), fk_(kin.make_result()) {}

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
    double stand_z = -1;         ///< pelvis height while standing (gait gain 0) [m]; < 0 = pelvis_z.
    double bob = 0.0;            ///< pelvis rise at mid-stance / dip at double support [m].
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
      // Height: the standing height blends into the walking one with the gait gain; while walking
      // the pelvis rises by `bob` over the stance leg (mid-swing of the other, phase π/2 mod π)
      // and dips by as much in double support (phase 0 mod π), so the stance knee can straighten.
      const double z_stand = w.stand_z < 0 ? w.pelvis_z : w.stand_z;
      const double z = z_stand + gain * (w.pelvis_z - z_stand) - gain * w.bob * std::cos(2 * phase);
      const Vector3d p_root(x.x() + sway.x(), x.y() + sway.y(), z);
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
};

// ---------------------------------------------------------------------------------------------
// Get-ups: keyframes solved by whole-body damped-least-squares IK.
//
// A key gives a time, a nominal pose (joints + root orientation, hand-written), the set of body
// contacts that carry load, and the contacts the CoM has to lie over. Pass 1 solves every key in
// turn: contacts that were already down at the previous key keep their floor position (no sliding),
// new ones only have to touch the floor, nothing may go below it, and the CoM is pulled inside the
// support hull by a margin. Pass 2 interpolates the solved keys (monotone Hermite for joints and
// root position, squad for the root orientation) and re-solves every frame, warm-started from the
// previous one, with the contacts that persist over its interval held in place and the
// no-penetration rows (no CoM row: the keys place the CoM, the clip check measures every frame);
// the result is then grounded (lowest point at z = 0).

/// Contacts: bit flags. A contact is a set of point rows on one link: "z rows" put link points at a
/// height (their sphere radius: the surface touches z = 0), one "xy reference" point is held still
/// in the horizontal plane while the contact persists.
enum ContactBit : unsigned {
  kHandL = 1u << 0, kHandR = 1u << 1, kKneeL = 1u << 2, kKneeR = 1u << 3,
  kToeL = 1u << 4, kToeR = 1u << 5, kHeelL = 1u << 6, kHeelR = 1u << 7,
  kChest = 1u << 8, kBack = 1u << 9,
};
constexpr unsigned kHands = kHandL | kHandR, kKnees = kKneeL | kKneeR, kToes = kToeL | kToeR;
constexpr unsigned kFeet = kToes | kHeelL | kHeelR;
constexpr int kNumContacts = 10;
constexpr unsigned kHeels = kHeelL | kHeelR;
/// Sentinel of GetupKey::com_over: no CoM row (the body lies on the floor; grounding decides).
constexpr unsigned kNaturalSupport = ~0u;

struct ContactDef {
  int link = -1;
  Vector3d xy_ref_L = Vector3d::Zero();
  std::vector<std::pair<Vector3d, double>> z_rows;  ///< (point in link frame, target height).
};

struct GetupState {
  Vector3d p = Vector3d::Zero();
  Quaterniond R = Quaterniond::Identity();
  Joints q{};
};

struct GetupKey {
  double t = 0.0;
  Quaterniond R_nominal = Quaterniond::Identity();
  Joints q_nominal{};
  unsigned contacts = 0;              ///< contacts down at this key.
  unsigned com_over = kNaturalSupport;  ///< support the CoM must lie over at this key.
  double com_margin = 0.04;           ///< required depth of the CoM inside that hull [m].
  bool rest = false;                  ///< the trunk and legs also lie on the floor (their lowest point at z = 0).
  Vector2d root_shift = Vector2d::Zero();  ///< nominal root xy displacement from the previous key.
  double w_root_xy = 0.02;            ///< weight of the nominal root xy (rolls: strong).
  bool symmetric = false;             ///< left-right symmetric pose (heading = sym_yaw).
  double sym_yaw = 0.0;
  // Filled by pass 1.
  GetupState solved;
  std::array<Vector2d, kNumContacts> contact_xy{};
};

struct GetupTask {
  unsigned contacts = 0;   ///< contacts with z rows.
  unsigned pinned = 0;     ///< subset whose xy reference is held at contact_xy.
  bool rest = false;       ///< row: lowest point of everything but the arms at z = 0.
  std::array<Vector2d, kNumContacts> contact_xy{};
  bool com = true;
  unsigned com_over = kNaturalSupport;
  double com_margin = 0.02;
  GetupState nominal;
  double w_q = 0.1, w_R = 0.3, w_xy = 0.02, w_z = 0.0;
  /// Left-right symmetric about the vertical plane through `sym_p` with heading `sym_yaw`: the
  /// solution is projected onto symmetric poses after every step (the prone get-up is symmetric).
  bool symmetric = false;
  double sym_yaw = 0.0;
  Vector2d sym_p = Vector2d::Zero();
};

// Projects a state onto the poses symmetric about the sagittal plane (heading yaw through p0):
// mirrored joints averaged, waist yaw/roll zero, root = Rz(yaw) Ry(pitch) on the plane.
void author_symmetrize(GetupState& s, double yaw, const Vector2d& p0) {
  // Per-joint mirror sign within a limb (+1: same angle on both sides, −1: opposite).
  const std::array<double, 6> leg = {1, -1, -1, 1, 1, -1};
  const std::array<double, 7> arm = {1, -1, -1, 1, -1, 1, -1};
  for (size_t i = 0; i < 6; ++i) {
    const double v = 0.5 * (s.q[i] + leg[i] * s.q[6 + i]);
    s.q[i] = v;
    s.q[6 + i] = leg[i] * v;
  }
  for (size_t i = 0; i < 7; ++i) {
    const double v = 0.5 * (s.q[15 + i] + arm[i] * s.q[22 + i]);
    s.q[15 + i] = v;
    s.q[22 + i] = arm[i] * v;
  }
  s.q[12] = s.q[13] = 0.0;
  const Eigen::Matrix3d Rh = Eigen::AngleAxisd(-yaw, Vector3d::UnitZ()).toRotationMatrix() * s.R.toRotationMatrix();
  const double pitch = std::atan2(Rh(0, 2), Rh(2, 2));
  s.R = author_rot(yaw, pitch);
  const Vector2d lateral(-std::sin(yaw), std::cos(yaw));
  const Vector2d d = s.p.head<2>() - p0;
  s.p.head<2>() -= lateral.dot(d) * lateral;
}

class GetupAuthor {
 public:
  explicit GetupAuthor(const motion::Kinematics& kin) : kin_(kin), fk_(kin.make_result()) {
    const auto def = [&](const char* link, Vector3d ref, std::vector<std::pair<Vector3d, double>> rows) {
      ContactDef d;
      d.link = kin.require_link(link);
      d.xy_ref_L = ref;
      d.z_rows = std::move(rows);
      return d;
    };
    // Palm: the wrist_yaw capsule (radius 3 cm, axis = link x from 0 to 0.1 m) lying flat.
    // Knee: the upper end sphere of the shin capsule (radius 4 cm). Toe / heel: the sole spheres
    // (radius 1.5 cm) of the ankle_roll link.
    for (int s = 0; s < 2; ++s) {
      const double y = s == 0 ? 1.0 : -1.0;
      const std::string side = s == 0 ? "left_" : "right_";
      contacts_[static_cast<size_t>(0 + s)] =
          def((side + "wrist_yaw_link").c_str(), Vector3d(0.05, 0, 0), {{Vector3d(0.0, 0, 0), 0.03}, {Vector3d(0.1, 0, 0), 0.03}});
      contacts_[static_cast<size_t>(2 + s)] =
          def((side + "knee_link").c_str(), Vector3d(0.005, 0, -0.02), {{Vector3d(0.005, 0, -0.02), 0.04}});
      contacts_[static_cast<size_t>(4 + s)] = def((side + "ankle_roll_link").c_str(), Vector3d(0.12, 0, -0.02),
                                                  {{Vector3d(0.12, 0.03 * y, -0.02), 0.015}, {Vector3d(0.12, -0.03 * y, -0.02), 0.015}});
      contacts_[static_cast<size_t>(6 + s)] = def((side + "ankle_roll_link").c_str(), Vector3d(-0.05, 0, -0.02),
                                                  {{Vector3d(-0.05, 0.025, -0.02), 0.015}, {Vector3d(-0.05, -0.025, -0.02), 0.015}});
    }
    // Chest / back: the front / back face of the torso box (13 × 19.5 × 30 cm, centre (0.0085, 0,
    // 0.151) in torso_link) flat on the floor.
    contacts_[8] = def("torso_link", Vector3d(0.0736, 0, 0.15), {{Vector3d(0.0736, 0.09, 0.02), 0.0}, {Vector3d(0.0736, -0.09, 0.02), 0.0}, {Vector3d(0.0736, 0, 0.28), 0.0}});
    contacts_[9] = def("torso_link", Vector3d(-0.0566, 0, 0.15), {{Vector3d(-0.0566, 0.09, 0.02), 0.0}, {Vector3d(-0.0566, -0.09, 0.02), 0.0}, {Vector3d(-0.0566, 0, 0.28), 0.0}});
    // One mask per link that has colliders (for the no-penetration rows).
    for (int l = 0; l < kin.num_links(); ++l) {
      bool has = false;
      for (const motion::Collider& c : kin.colliders()) has = has || c.link == l;
      if (!has) continue;
      std::vector<char> m(static_cast<size_t>(kin.num_links()), 0);
      m[static_cast<size_t>(l)] = 1;
      link_masks_.push_back(std::move(m));
    }
    rest_mask_.assign(static_cast<size_t>(kin.num_links()), 1);
    for (int l = 0; l < kin.num_links(); ++l) {
      const std::string& nm = kin.link_name(l);
      if (nm.find("elbow") != std::string::npos || nm.find("wrist") != std::string::npos) rest_mask_[static_cast<size_t>(l)] = 0;
    }
    // Joint bounds: the URDF limits less 0.02 rad; hip pitch and knee also within ±2.05 rad of the
    // policy's default pose (q_default: hip pitch −0.1, knee 0.3), i.e. |a| ≤ 8.2 at action scale 0.25.
    for (size_t j = 0; j < lo_.size(); ++j) {
      lo_[j] = kin.q_lower()[j] + 0.02;
      hi_[j] = kin.q_upper()[j] - 0.02;
    }
    // Hip yaw within ±0.6 rad: the contact rows alone would accept legs twisted by 100° and more.
    for (size_t b : {size_t{0}, size_t{6}}) {
      lo_[b + 0] = std::max(lo_[b + 0], -0.1 - 2.05);
      hi_[b + 3] = std::min(hi_[b + 3], 0.3 + 2.45);  // the kneel-sit needs ≈ 2.7 rad (|a| ≈ 9.6)
      lo_[b + 2] = std::max(lo_[b + 2], -0.6);
      hi_[b + 2] = std::min(hi_[b + 2], 0.6);
    }
    // Hip roll: at most 0.5 rad outward, 0.3 rad inward (no splits).
    lo_[1] = std::max(lo_[1], -0.3);
    hi_[1] = std::min(hi_[1], 0.5);
    lo_[7] = std::max(lo_[7], -0.5);
    hi_[7] = std::min(hi_[7], 0.3);
  }

  const motion::Kinematics& kin() const { return kin_; }

  void forward(const GetupState& s) { kin_.forward(s.p, s.R, s.q.data(), fk_); }

  Vector3d contact_ref_W(int c) const {
    const ContactDef& d = contacts_[static_cast<size_t>(c)];
    return motion::Kinematics::point_W(fk_, d.link, d.xy_ref_L);
  }

  // The xy of the support the CoM has to lie over, for the current fk_.
  void support_xy(unsigned over, std::vector<Vector2d>& pts) {
    pts.clear();
    for (int c = 0; c < kNumContacts; ++c) {
      if (!(over & (1u << c))) continue;
      const ContactDef& d = contacts_[static_cast<size_t>(c)];
      for (const auto& row : d.z_rows) pts.push_back(motion::Kinematics::point_W(fk_, d.link, row.first).head<2>());
    }
  }

  // Mean xy of the z-row points of the contacts com_over_ (for the current fk_).
  Vector2d support_centroid() const {
    Vector2d c = Vector2d::Zero();
    int n = 0;
    for (int k = 0; k < kNumContacts; ++k) {
      if (!(com_over_ & (1u << k))) continue;
      const ContactDef& d = contacts_[static_cast<size_t>(k)];
      for (const auto& row : d.z_rows) {
        c += motion::Kinematics::point_W(fk_, d.link, row.first).head<2>();
        ++n;
      }
    }
    return n ? Vector2d(c / n) : c;
  }

  // Gauss-Newton with Levenberg damping on the weighted rows of `task`; numeric Jacobian.
  GetupState solve(GetupState s, const GetupTask& task, int iterations) {
    constexpr int n = 6 + motion::kNumJoints;
    std::vector<Vector2d> sup, hull;
    for (int it = 0; it < iterations; ++it) {
      forward(s);
      // Row set frozen for this iteration: penetrating links, the CoM target.
      std::vector<size_t> pen;
      for (size_t m = 0; m < link_masks_.size(); ++m)
        if (kin_.lowest_height(fk_, Vector3d::UnitZ(), nullptr, &link_masks_[m]) < 0.0) pen.push_back(m);
      // With contacts down the floor is at z = 0; without, the body is grounded afterwards, so
      // penetration is measured from the current lowest point only if no contact holds it.
      if (!task.contacts) pen.clear();  // no contact holds the body: it is grounded afterwards
      bool com_row = false;
      Vector2d com_target = Vector2d::Zero();
      if (task.com && task.com_over != kNaturalSupport) {
        com_over_ = task.com_over;
        support_xy(task.com_over, sup);
        motion::convex_hull_2d(sup, hull);
        const Vector2d c = kin_.com_W(fk_).head<2>();
        const double d = motion::signed_hull_distance(hull, c);
        if (std::isfinite(d) && d > -task.com_margin && !hull.empty()) {
          Vector2d centroid = Vector2d::Zero();
          for (const Vector2d& h : hull) centroid += h;
          centroid /= static_cast<double>(hull.size());
          const Vector2d dir = (centroid - c).normalized();
          com_target = c + std::min(d + task.com_margin, (centroid - c).norm()) * dir - support_centroid();
          com_row = true;
        }
      }
      const auto measure = [&](const GetupState& x, Eigen::VectorXd& m) {
        forward(x);
        std::vector<double> v;
        v.reserve(80);
        for (int c = 0; c < kNumContacts; ++c) {
          if (!(task.contacts & (1u << c))) continue;
          const ContactDef& d = contacts_[static_cast<size_t>(c)];
          if (task.pinned & (1u << c)) {
            const Vector3d r = motion::Kinematics::point_W(fk_, d.link, d.xy_ref_L);
            v.push_back(r.x());
            v.push_back(r.y());
          }
          for (const auto& row : d.z_rows) v.push_back(motion::Kinematics::point_W(fk_, d.link, row.first).z());
        }
        for (size_t m2 : pen) v.push_back(kin_.lowest_height(fk_, Vector3d::UnitZ(), nullptr, &link_masks_[m2]));
        if (task.rest) v.push_back(kin_.lowest_height(fk_, Vector3d::UnitZ(), nullptr, &rest_mask_));
        if (com_row) {
          // Relative to the centroid of the support points: invariant to moving the whole body.
          const Vector2d c = kin_.com_W(fk_).head<2>() - support_centroid();
          v.push_back(c.x());
          v.push_back(c.y());
        }
        for (double qj : x.q) v.push_back(qj);
        const Vector3d r = author_log(x.R * task.nominal.R.conjugate());
        for (int a = 0; a < 3; ++a) v.push_back(r[a]);
        for (int a = 0; a < 3; ++a) v.push_back(x.p[a]);
        m = Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
      };
      // Targets and weights in the same order.
      std::vector<double> tv, wv;
      for (int c = 0; c < kNumContacts; ++c) {
        if (!(task.contacts & (1u << c))) continue;
        const ContactDef& d = contacts_[static_cast<size_t>(c)];
        if (task.pinned & (1u << c)) {
          tv.push_back(task.contact_xy[static_cast<size_t>(c)].x());
          tv.push_back(task.contact_xy[static_cast<size_t>(c)].y());
          wv.push_back(10.0);
          wv.push_back(10.0);
        }
        for (const auto& row : d.z_rows) {
          tv.push_back(row.second);
          wv.push_back(10.0);
        }
      }
      for (size_t i = 0; i < pen.size(); ++i) {
        tv.push_back(0.0);
        wv.push_back(10.0);
      }
      if (task.rest) {
        tv.push_back(0.0);
        wv.push_back(10.0);
      }
      if (com_row) {
        tv.push_back(com_target.x());
        tv.push_back(com_target.y());
        wv.push_back(5.0);
        wv.push_back(5.0);
      }
      for (double qj : task.nominal.q) {
        tv.push_back(qj);
        wv.push_back(task.w_q);
      }
      for (int a = 0; a < 3; ++a) {
        tv.push_back(0.0);
        wv.push_back(task.w_R);
      }
      for (int a = 0; a < 3; ++a) {
        tv.push_back(task.nominal.p[a]);
        wv.push_back(a < 2 ? task.w_xy : task.w_z);
      }
      Eigen::VectorXd m0, m1;
      measure(s, m0);
      const Eigen::VectorXd t = Eigen::Map<Eigen::VectorXd>(tv.data(), static_cast<Eigen::Index>(tv.size()));
      const Eigen::VectorXd w = Eigen::Map<Eigen::VectorXd>(wv.data(), static_cast<Eigen::Index>(wv.size()));
      const Eigen::VectorXd e = t - m0;
      Eigen::MatrixXd J(m0.size(), n);
      constexpr double kEps = 1e-6;
      for (int c = 0; c < n; ++c) {
        GetupState x = s;
        if (c < 3) x.p[c] += kEps;
        else if (c < 6) x.R = author_exp(kEps * Vector3d::Unit(c - 3)) * x.R;
        else x.q[static_cast<size_t>(c - 6)] += kEps;
        measure(x, m1);
        J.col(c) = (m1 - m0) / kEps;
      }
      const Eigen::MatrixXd Jw = w.asDiagonal() * J;
      Eigen::MatrixXd A = Jw.transpose() * Jw;
      A.diagonal().array() += 1e-4;
      Eigen::VectorXd dx = A.ldlt().solve(Jw.transpose() * (w.asDiagonal() * e));
      const double step = dx.norm();
      if (step > max_step_) dx *= max_step_ / step;  // trust region
      s.p += dx.head<3>();
      s.R = (author_exp(dx.segment<3>(3)) * s.R).normalized();
      for (size_t j = 0; j < s.q.size(); ++j)
        s.q[j] = std::clamp(s.q[j] + dx[static_cast<Eigen::Index>(6 + j)], lo_[j], hi_[j]);
      if (task.symmetric) author_symmetrize(s, task.sym_yaw, task.sym_p);
      if (dx.norm() < 1e-7) break;
    }
    return s;
  }

  // Lowest point to z = 0 by a vertical shift of the root.
  void ground(GetupState& s) {
    forward(s);
    s.p.z() -= kin_.lowest_height(fk_, Vector3d::UnitZ());
  }

  // Pass 1: solves the keys in order.
  void solve_keys(std::vector<GetupKey>& keys) {
    GetupState prev;
    prev.p = Vector3d(0, 0, 0.2);
    for (size_t i = 0; i < keys.size(); ++i) {
      GetupKey& k = keys[i];
      const unsigned before = i > 0 ? keys[i - 1].contacts : 0u;
      GetupTask task;
      task.contacts = k.contacts;
      task.pinned = k.contacts & before;
      if (i > 0) task.contact_xy = keys[i - 1].contact_xy;
      task.com_over = k.com_over;
      task.com_margin = k.com_margin;
      task.rest = k.rest;
      task.nominal.q = k.q_nominal;
      task.nominal.R = k.R_nominal;
      task.nominal.p = prev.p + Vector3d(k.root_shift.x(), k.root_shift.y(), 0.0);
      task.w_xy = i == 0 ? 1.0 : k.w_root_xy;
      task.w_q = 0.15;
      task.w_R = 0.4;
      task.symmetric = k.symmetric;
      task.sym_yaw = k.sym_yaw;
      task.sym_p = prev.p.head<2>();
      GetupState s = task.nominal;
      if (i > 0) s = prev;
      // Continuation: the nominal pose moves from the previous solution to this key's in steps.
      const GetupTask final_task = task;
      constexpr int kStages = 5;
      for (int stage = 1; stage <= kStages; ++stage) {
        const double w = static_cast<double>(stage) / kStages;
        if (i > 0) {
          for (size_t j = 0; j < s.q.size(); ++j) task.nominal.q[j] = (1 - w) * prev.q[j] + w * k.q_nominal[j];
          task.nominal.R = prev.R.slerp(w, k.R_nominal);
        }
        s = solve(s, stage == kStages ? final_task : task, stage == kStages ? 60 : 20);
        if (!k.contacts) ground(s);
      }
      forward(s);
      if (debug_)
        std::fprintf(stderr, "key t=%.2f root (%.3f %.3f %.3f) com (%.3f %.3f %.3f) hp %.2f kn %.2f an %.2f\n", k.t, s.p.x(), s.p.y(),
                     s.p.z(), kin_.com_W(fk_).x(), kin_.com_W(fk_).y(), kin_.com_W(fk_).z(), s.q[0], s.q[3], s.q[4]);
      k.solved = s;
      k.contact_xy = task.contact_xy;
      for (int c = 0; c < kNumContacts; ++c)
        if (k.contacts & (1u << c)) {
          k.contact_xy[static_cast<size_t>(c)] = contact_ref_W(c).head<2>();
          if (debug_) std::fprintf(stderr, "   contact %d at (%.3f %.3f), z %.3f\n", c, contact_ref_W(c).x(), contact_ref_W(c).y(), contact_ref_W(c).z());
        }
      prev = s;
    }
  }

  // Pass 2: interpolate, re-solve per frame, ground.
  motion::MotionClip render(const std::string& name, std::vector<GetupKey>& keys) {
    solve_keys(keys);
    const size_t n = keys.size();
    std::vector<double> t(n);
    for (size_t i = 0; i < n; ++i) t[i] = keys[i].t;
    std::array<std::vector<double>, motion::kNumJoints + 3> slopes;
    for (size_t j = 0; j < slopes.size(); ++j) {
      std::vector<double> y(n);
      for (size_t i = 0; i < n; ++i)
        y[i] = j < 3 ? keys[i].solved.p[static_cast<Eigen::Index>(j)] : keys[i].solved.q[j - 3];
      slopes[j] = author_pchip_slopes(t, y);
    }
    std::vector<Quaterniond> R(n);
    for (size_t i = 0; i < n; ++i) R[i] = keys[i].solved.R;
    const std::vector<Quaterniond> S = author_squad_controls(R);

    const int frames = static_cast<int>(std::lround(t.back() * kFps)) + 1;
    motion::MotionClip clip;
    clip.name = name;
    clip.fps = kFps;
    clip.resize(frames);
    GetupState prev_solved, prev_nominal, prev_nominal_next;
    for (int k = 0; k < frames; ++k) {
      const double tk = std::min(k / kFps, t.back());
      size_t i = 0;
      while (i + 2 < n && tk >= t[i + 1]) ++i;
      const double h = t[i + 1] - t[i];
      const double u = std::clamp((tk - t[i]) / h, 0.0, 1.0);
      GetupState s;
      const GetupState &a = keys[i].solved, &b = keys[i + 1].solved;
      for (size_t j = 0; j < slopes.size(); ++j) {
        const double y0 = j < 3 ? a.p[static_cast<Eigen::Index>(j)] : a.q[j - 3];
        const double y1 = j < 3 ? b.p[static_cast<Eigen::Index>(j)] : b.q[j - 3];
        const double y = author_hermite(y0, y1, slopes[j][i], slopes[j][i + 1], h, u);
        if (j < 3) s.p[static_cast<Eigen::Index>(j)] = y;
        else s.q[j - 3] = y;
      }
      s.R = R[i].slerp(u, R[i + 1]).slerp(2 * u * (1 - u), S[i].slerp(u, S[i + 1])).normalized();
      GetupTask task;
      task.contacts = task.pinned = keys[i].contacts & keys[i + 1].contacts;
      task.contact_xy = keys[i].contact_xy;
      task.com = false;  // see the header comment
      task.rest = keys[i].rest && keys[i + 1].rest;
      task.symmetric = keys[i].symmetric && keys[i + 1].symmetric;
      task.sym_yaw = keys[i].sym_yaw;
      task.sym_p = keys[i].solved.p.head<2>();
      task.nominal = s;
      // The root follows the interpolated keys closely; the limbs absorb the contact corrections.
      task.w_q = 0.3;
      task.w_R = 1.0;
      task.w_xy = 5.0;
      task.w_z = 5.0;
      prev_nominal_next = s;
      double change = (a.p - b.p).norm();
      for (size_t j = 0; j < a.q.size(); ++j) change += std::abs(a.q[j] - b.q[j]);
      if (change < 1e-3) {
        s = a;  // a hold: keep the solved key exactly (the clip ends at rest)
      } else if (u > 0.0 && u < 1.0) {
        // Warm start from the previous frame's solution moved by the change of the interpolated
        // state (keeps consecutive frames on the same IK branch), regularized to the interpolation.
        GetupState init = s;
        if (k > 0) {
          init.p = prev_solved.p + (s.p - prev_nominal.p);
          init.R = (s.R * prev_nominal.R.conjugate() * prev_solved.R).normalized();
          for (size_t j = 0; j < init.q.size(); ++j)
            init.q[j] = std::clamp(prev_solved.q[j] + (s.q[j] - prev_nominal.q[j]), lo_[j], hi_[j]);
        }
        max_step_ = 0.05;
        s = solve(init, task, 12);
        max_step_ = 0.2;
      } else {
        s = u <= 0.0 ? a : b;
      }
      ground(s);
      prev_solved = s;
      prev_nominal = prev_nominal_next;
      clip.p_WR.col(k) = s.p;
      Eigen::Vector4d c = s.R.coeffs();
      if (k > 0 && c.dot(clip.quat_WR.col(k - 1)) < 0) c = -c;
      clip.quat_WR.col(k) = c;
      for (int j = 0; j < motion::kNumJoints; ++j) clip.q(j, k) = s.q[static_cast<size_t>(j)];
    }
    return clip;
  }

 private:
  const motion::Kinematics& kin_;
  motion::FkResult fk_;
  std::array<ContactDef, kNumContacts> contacts_;
  std::vector<std::vector<char>> link_masks_;
  std::vector<char> rest_mask_;
  double max_step_ = 0.2;
 public:
  bool debug_ = false;
 private:
  unsigned com_over_ = 0;
  Joints lo_{}, hi_{};
};

// ---------------------------------------------------------------------------------------------
// Get-up keyframes. Orientation: R = Rz(yaw) Ry(pitch) Rz(spin); prone = pitch +π/2 (chest down,
// head toward +x after yaw 0), supine = pitch −π/2, side lying = spin ±π/2 about the spine.

struct AuthoredGetup {
  motion::MotionClip clip;
  double hands_off_time = 0.0;   ///< end of the recovery phase (the upright kneel-sit: hands off, knees and toes down).
  double kneel_time = 0.0;       ///< start of the transition phase (hips sit back, the hands leave the floor).
  std::vector<std::pair<double, std::string>> key_poses;  ///< (time, pose name) with their loaded bodies.
  std::vector<std::vector<std::string>> key_bodies;
};

// Keys of the prone get-up from the chest-down lying pose on, heading `yaw`, times from t0 (before
// the pace factor): palms beside the chest → push-up on hands and knees → hands and knees with the
// toes tucked → hips sit back, hands off (knees and toes) → upright kneel-sit → squat on flat feet →
// stand. Left-right symmetric.
void author_prone_keys(std::vector<GetupKey>& keys, double t0, double yaw, bool with_lying) {
  const double h = M_PI / 2;
  const auto add = [&](double dt, double pitch, const AuthorPose& p, unsigned contacts, unsigned com_over) {
    GetupKey k;
    k.t = t0 + dt;
    k.R_nominal = author_rot(yaw, pitch);
    k.q_nominal = p.q;
    k.contacts = contacts;
    k.com_over = com_over;
    k.symmetric = true;
    k.sym_yaw = yaw;
    keys.push_back(k);
  };
  AuthorPose lying, hands, push, fours, kneel, kneel_sit, squat, half, stand;
  lying.legs(0.0, 0.05, 0.05, 0.0).arms(0.0, 0.15, 1.4);
  hands.legs(0.0, 0.05, 0.1, 0.2).arms(0.4, 0.35, -0.6);                  // palms beside the chest
  push.legs(-0.4, 0.08, 0.6, 0.1).arms(-0.4, 0.25, -0.6).waist(0, 0, 0.0);  // push up, knees start under
  fours.legs(-1.4, 0.1, 1.6, -0.2).arms(-1.3, 0.2, -0.4);                  // hands and knees
  kneel.legs(-1.9, 0.1, 2.6, 0.0).arms(-1.2, 0.2, -0.3).waist(0, 0, 0.3);  // hips back over the heels, toes tucked
  kneel_sit.legs(-0.8, 0.1, 2.7, 0.0).arms(-0.3, 0.2, 0.8);                // upright on the knees and toes
  squat.legs(-1.9, 0.15, 2.2, -0.8).arms(-1.0, 0.2, 0.5).waist(0, 0, 0.3);
  half.legs(-1.0, 0.1, 1.4, -0.55).arms(-0.4, 0.2, 0.8).waist(0, 0, 0.1);
  stand.legs(-0.1, 0.0, 0.3, -0.2).arms(0.2, 0.2, 1.2);
  if (with_lying) {
    add(0.0, h, lying, kChest | kToes, kChest | kToes);
    add(0.3, h, lying, kChest | kToes, kChest | kToes);
  }
  add(0.7, h, hands, kChest | kToes | kHands, kHands | kToes);
  add(1.3, h - 0.5, push, kHands | kKnees, kHands | kKnees);
  add(1.9, h - 0.1, fours, kHands | kKnees | kToes, kHands | kKnees);
  add(2.5, 0.9, kneel, kKnees | kToes, kKnees | kToes);  // the hands leave as the hips sit back
  add(3.0, 0.2, kneel_sit, kKnees | kToes, kKnees | kToes);
  add(3.6, 0.5, squat, kFeet, kFeet);
  add(4.3, 0.3, half, kFeet, kFeet);
  add(5.0, 0.0, stand, kFeet, kFeet);
  add(5.4, 0.0, stand, kFeet, kFeet);
}

constexpr double kGetupPace = 0.8;

AuthoredGetup author_getup(GetupAuthor& au, const std::string& name, const std::string& start) {
  std::vector<GetupKey> keys;
  AuthorPose lying;
  lying.legs(0.0, 0.05, 0.05, 0.0).arms(0.0, 0.15, 1.4);
  double t0 = 0.0, yaw = 0.0;
  const auto roll_key = [&](double t, double spin, const AuthorPose& p, double shift, unsigned contacts = 0) {
    GetupKey k;
    k.contacts = contacts;
    k.com_over = contacts & ~(kKneeL | kHandL) ? contacts : kNaturalSupport;
    k.t = t;
    k.R_nominal = author_rot(0.0, -M_PI / 2, spin);  // face up, head toward +x, then about the spine
    k.q_nominal = p.q;
    // Rolling without slipping on a body of ≈ 11 cm radius: the root moves sideways (world −y for
    // a roll toward the right side) by r Δθ.
    k.root_shift = Vector2d(0.0, -shift);
    k.w_root_xy = 1.0;
    keys.push_back(k);
  };
  if (start == "supine" || start == "side") {
    // A log roll over the right side. On the side the top (left) hand is put down in front of the
    // chest and the top knee comes down in front as the body turns over them onto the chest.
    AuthorPose tuck, side, over;
    tuck.leg(0, -0.7, -0.1, 0.8, 0.0).leg(1, -0.1, 0.05, 0.2, 0.0).arm(0, -0.9, -0.1, 0.6).arm(1, 0.0, 0.1, 1.2);
    side.leg(0, -1.4, -0.2, 1.4, 0.0).leg(1, -0.2, 0.05, 0.4, 0.0).arm(0, -1.4, -0.4, 0.2).arm(1, -0.2, 0.1, 1.2);
    over.leg(0, -1.0, 0.0, 1.1, 0.0).leg(1, -0.1, 0.05, 0.2, 0.0).arm(0, -0.6, 0.1, -0.2).arm(1, 0.0, 0.2, 1.3);
    const double r = 0.11;
    const unsigned side_support = kKneeL | kHandL;
    if (start == "supine") {
      roll_key(0.0, 0.0, lying, 0.0, kBack | kHeels);
      roll_key(0.3, 0.0, lying, 0.0, kBack | kHeels);
      roll_key(0.8, -0.5, tuck, r * 0.5);
      roll_key(1.3, -M_PI / 2, side, r * (M_PI / 2 - 0.5), side_support);
      t0 = 1.3;
    } else {
      roll_key(0.0, -M_PI / 2, side, 0.0, side_support);
      roll_key(0.3, -M_PI / 2, side, 0.0, side_support);
      t0 = 0.3;
    }
    roll_key(t0 + 0.5, -2.4, over, r * (2.4 - M_PI / 2), side_support);
    // Face down, the top arm and leg still spread out from the roll (they come back over the
    // body's side, not under it).
    AuthorPose spread = lying;
    spread.leg(0, -0.3, 0.2, 0.4, 0.0).arm(0, -0.3, 1.0, 0.0);
    roll_key(t0 + 0.9, -M_PI, spread, r * (M_PI - 2.4), kChest | kToes);
    // -π spin about the spine = prone with heading π.
    yaw = M_PI;
    t0 += 0.9 - 0.3;  // the prone keys' lying hold (0.3 s) is replaced by the roll's last key
    author_prone_keys(keys, t0, yaw, false);
  } else {
    author_prone_keys(keys, 0.0, 0.0, true);
  }
  AuthoredGetup g;
  // Key times of the prone part (relative to its own t0): kneel at 2.5, squat with hands at 3.1,
  // hands off at 3.6.
  g.kneel_time = t0 + 2.5;
  g.hands_off_time = t0 + 3.0;
  g.key_poses = {{t0 + 1.3, "push_up"}, {t0 + 1.9, "hands_knees"}, {t0 + 2.5, "kneel"}, {t0 + 3.0, "kneel_sit"}, {t0 + 3.6, "squat"}};
  g.key_bodies = {{"left_hand", "right_hand", "left_knee", "right_knee"},
                  {"left_hand", "right_hand", "left_knee", "right_knee", "left_foot", "right_foot"},
                  {"left_knee", "right_knee", "left_foot", "right_foot"},
                  {"left_knee", "right_knee", "left_foot", "right_foot"},
                  {"left_foot", "right_foot"}};
  // All key times are authored at a comfortable pace and compressed by kGetupPace into the 4-6 s
  // of learned get-ups (HoST, HumanUP: ≈ 2-5 s); the poses do not depend on the timing.
  for (GetupKey& k : keys) k.t *= kGetupPace;
  g.kneel_time *= kGetupPace;
  g.hands_off_time *= kGetupPace;
  for (auto& kp : g.key_poses) kp.first *= kGetupPace;
  g.clip = au.render(name, keys);
  return g;
}

// The check of docs/motions.md for one clip: CoM vs support hull, penetration, chest, limits,
// and the heights of the load-bearing bodies at the key poses.
void author_check_report(const motion::Kinematics& kin, const motion::MotionClip& c,
                         const std::vector<motion::KeyPoseProbe>& probes, bool frames = false) {
  const motion::ClipCheck r = motion::check_clip(kin, c);
  if (frames)
    for (int k = 0; k < c.num_frames(); ++k) {
      const motion::FrameCheck& f = r.frames[static_cast<size_t>(k)];
      std::printf("  %3d t %.2f root z %.3f  CoM %+.3f m (%2d pts) %.2f m/s%s lowest %+.4f chest %+.2f\n", k, k / c.fps,
                  c.p_WR(2, k), f.com_distance, f.support_size, f.com_speed, f.slow ? " slow" : "     ", f.lowest_z, f.chest_down);
    }
  std::printf("%-13s %4d fr %5.2f s  CoM outside hull: %5.1f %% of frames, %5.1f %% of %3d slow (%5.1f %% > 2 cm)  "
              "worst %+.3f m (slow %+.3f)  penetration %.4f m  float %.4f m  chest down max %+.2f  limit excess %.3f\n",
              c.name.c_str(), c.num_frames(), c.duration(), 100 * r.frac_outside, 100 * r.frac_outside_slow, r.slow_frames,
              100 * r.frac_outside_slow_tol, r.worst_distance, r.worst_distance_slow, r.max_penetration, r.max_float,
              r.max_chest_down, r.max_joint_excess);
  motion::FkResult fk = kin.make_result();
  for (const motion::KeyPoseProbe& p : probes) {
    if (p.clip != c.name + ".csv" || p.frame >= c.num_frames()) continue;
    const Eigen::VectorXd q = c.q.col(p.frame);
    kin.forward(c.p_WR.col(p.frame), c.orientation(p.frame), q.data(), fk);
    std::printf("    %-12s frame %3d:", p.pose.c_str(), p.frame);
    for (const std::string& b : p.bodies) std::printf(" %s %.3f", b.c_str(), motion::body_height(kin, fk, motion::body_group_links(kin, b)));
    std::printf("\n");
  }
}

// Joint-space reach of a clip: max |q − q_default| / 0.25 at hip pitch and knee (the policy action).
double author_max_action(const motion::MotionClip& c) {
  double a = 0.0;
  for (int k = 0; k < c.num_frames(); ++k)
    for (int b : {0, 6}) {
      a = std::max(a, std::abs(c.q(b, k) + 0.1) / 0.25);
      a = std::max(a, std::abs(c.q(b + 3, k) - 0.3) / 0.25);
    }
  return a;
}

// Prints the check of every clip of `dir` named in its manifest (and keyposes.txt if present).
int author_check_dir(const motion::Kinematics& kin, const std::string& dir, bool frames) {
  const std::string kp = dir + "/keyposes.txt";
  const std::vector<motion::KeyPoseProbe> probes =
      std::filesystem::exists(kp) ? motion::load_key_poses(kp) : std::vector<motion::KeyPoseProbe>{};
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".csv") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) {
    motion::MotionClip c = motion::load_lafan_g1_csv(dir + "/" + n, kFps);
    c.name = n.substr(0, n.size() - 4);
    author_check_report(kin, c, probes, frames);
    std::printf("    max |a| at hip pitch / knee (q_default + 0.25 a): %.1f\n", author_max_action(c));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string urdf = UNIRELO_G1_URDF_DEFAULT;
  std::string out = UNIRELO_MOTION_DATA_DIR_DEFAULT;
  std::string check_dir;
  bool report = false, frames = false, stand_clip = false;
  double walk_height = Author::WalkParams{}.pelvis_z, stand_height = -1, walk_bob = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--urdf" && i + 1 < argc) {
      urdf = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--check" && i + 1 < argc) {
      check_dir = argv[++i];
    } else if ((a == "--walk-height" || a == "--stand-height" || a == "--walk-bob") && i + 1 < argc) {
      const std::string v = argv[++i];
      const bool bob = a == "--walk-bob";
      const double lo = bob ? 0.0 : 0.55, hi = bob ? 0.05 : 0.82;
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(x >= lo && x <= hi)) {
        std::fprintf(stderr, "author_clips: %s: \"%s\" is not a height in [%.2f, %.2f] m\n", a.c_str(), v.c_str(), lo, hi);
        return 2;
      }
      (a == "--walk-height" ? walk_height : bob ? walk_bob : stand_height) = x;
    } else if (a == "--stand-clip") {
      stand_clip = true;
    } else if (a == "--report") {
      report = true;
    } else if (a == "--frames") {
      report = frames = true;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--urdf PATH] [--out DIR] [--walk-height Z] [--stand-height Z] [--walk-bob B] [--stand-clip] "
                   "[--report] [--frames] | "
                   "[--urdf PATH] --check DIR\n",
                   argv[0]);
      return 2;
    }
  }
  try {
    const motion::Kinematics kin = motion::Kinematics::from_urdf_file(urdf);
    if (!check_dir.empty()) return author_check_dir(kin, check_dir, frames);
    Author au(kin);
    GetupAuthor gu(kin);
    gu.debug_ = frames;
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
    std::string keyposes =
        "# Key poses of the get-up clips and the bodies that carry load there (written by author_clips;\n"
        "# read by the clip check, see docs/motions.md).\n"
        "#   <csv> <source frame> <pose> <body>...\n";
    const auto frame_of = [](double t) { return static_cast<int>(std::lround(t * kFps)); };
    std::vector<motion::KeyPoseProbe> probes;
    std::vector<motion::MotionClip> written;
    for (const char* start : {"prone", "supine", "side"}) {
      const std::string name = std::string("getup_") + start;
      const AuthoredGetup g = author_getup(gu, name, start);
      motion::write_lafan_g1_csv(g.clip, out + "/" + name + ".csv");
      written.push_back(g.clip);
      const int last = g.clip.num_frames() - 1;
      manifest += "clip " + name + ".csv recovery 30 0 " + std::to_string(frame_of(g.hands_off_time)) + "\n";
      manifest += "clip " + name + ".csv transition 30 " + std::to_string(frame_of(g.kneel_time)) + " " +
                  std::to_string(last) + "\n";
      for (size_t p = 0; p < g.key_poses.size(); ++p) {
        motion::KeyPoseProbe probe;
        probe.clip = name + ".csv";
        probe.frame = frame_of(g.key_poses[p].first);
        probe.pose = g.key_poses[p].second;
        probe.bodies = g.key_bodies[p];
        keyposes += probe.clip + " " + std::to_string(probe.frame) + " " + probe.pose;
        for (const std::string& b : probe.bodies) keyposes += " " + b;
        keyposes += "\n";
        probes.push_back(probe);
      }
    }
    struct WalkSpec {
      const char* name;
      double vx, vy, yaw_rate;
      int steps;
    };
    std::vector<WalkSpec> walks{WalkSpec{"walk_slow", 0.25, 0.0, 0.0, 10}, WalkSpec{"walk_fast", 0.45, 0.0, 0.0, 14},
                                WalkSpec{"walk_turn", 0.3, 0.0, 0.35, 14}, WalkSpec{"walk_back", -0.2, 0.0, 0.0, 8},
                                WalkSpec{"walk_side", 0.0, 0.12, 0.0, 8}};
    if (stand_clip) walks.push_back(WalkSpec{"stand", 0.0, 0.0, 0.0, 0});  // standing still, no step
    for (const WalkSpec& s : walks) {
      Author::WalkParams w;
      w.pelvis_z = walk_height;
      w.stand_z = stand_height;
      w.bob = walk_bob;
      if (s.steps == 0) w.stand = 2.0;  // the stand clip: 4 s at rest
      w.vx = s.vx;
      w.vy = s.vy;
      w.yaw_rate = s.yaw_rate;
      w.steps = s.steps;
      const motion::MotionClip c = au.walk(s.name, w);
      motion::write_lafan_g1_csv(c, out + "/" + std::string(s.name) + ".csv");
      written.push_back(c);
      manifest += std::string("clip ") + s.name + ".csv locomotion 30\n";
      // Standing still → first steps is a transition too (the whole of the stand clip).
      manifest += std::string("clip ") + s.name + ".csv transition 30 0 " +
                  std::to_string(std::min(c.num_frames() - 1, frame_of(w.stand + 2 * w.step_time))) + "\n";
    }
    for (const auto& [file, text] : {std::pair<std::string, std::string>{"manifest.txt", manifest}, {"keyposes.txt", keyposes}}) {
      std::FILE* f = std::fopen((out + "/" + file).c_str(), "w");
      if (!f) throw std::runtime_error(out + "/" + file + ": cannot write");
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
    std::printf("wrote %zu clips, %s/manifest.txt and keyposes.txt\n", written.size(), out.c_str());
    if (report)
      for (const motion::MotionClip& c : written) {
        author_check_report(kin, c, probes, frames && c.name.rfind("getup", 0) == 0);
        std::printf("    max |a| at hip pitch / knee (q_default + 0.25 a): %.1f\n", author_max_action(c));
      }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "author_clips: %s\n", e.what());
    return 1;
  }
  return 0;
}
