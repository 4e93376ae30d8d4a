// common.cpp — joint names, default pose and gains, enum names, the fallen-template file format.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "g1_common/joint_names.hpp"
#include "g1sim/g1sim.hpp"

namespace g1sim {

const std::array<const char*, kNumJoints>& joint_names() {
  static_assert(kNumJoints == g1_common::kNumJoints, "one joint count");
  return g1_common::kJointNames;
}

double effective_armature(const SimConfig& cfg, int joint) {
  const auto j = static_cast<std::size_t>(joint);
  return std::max(cfg.armature[j], cfg.armature_floor * cfg.gains.kd[j] * cfg.dt);
}

double gait_phase(double t, double period) noexcept {
  const double cycles = t / period;
  const double phi = cycles - std::floor(cycles);
  return phi < 1.0 ? phi : 0.0;  // rounding can give exactly 1 for a tiny negative remainder
}

bool gait_clock_running(const Eigen::Vector3d& u, double min_command) noexcept {
  return std::hypot(u.x(), u.y()) > min_command || std::abs(u.z()) > min_command;
}

JointArray default_pose() { return g1_common::kDefaultAngles; }

Gains::Gains() : kp{}, kd{} {
  const double leg_kp[6] = {100, 100, 100, 150, 40, 40}, leg_kd[6] = {2, 2, 2, 4, 2, 2};
  const double arm_kp[7] = {100, 100, 50, 50, 20, 20, 20}, arm_kd[7] = {2, 2, 2, 2, 1, 1, 1};
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i < 6; ++i) {
      kp[static_cast<std::size_t>(6 * side + i)] = leg_kp[i];
      kd[static_cast<std::size_t>(6 * side + i)] = leg_kd[i];
    }
    for (int i = 0; i < 7; ++i) {
      kp[static_cast<std::size_t>(15 + 7 * side + i)] = arm_kp[i];
      kd[static_cast<std::size_t>(15 + 7 * side + i)] = arm_kd[i];
    }
  }
  for (int i = 12; i < 15; ++i) {
    kp[static_cast<std::size_t>(i)] = 300;
    kd[static_cast<std::size_t>(i)] = 3;
  }
}

JointArray default_armature() {
  // Reflected rotor inertia by motor type (our values, see docs/simulation.md): 7520-14 (hip
  // pitch/yaw, waist yaw), 7520-22 (hip roll, knee), 2 x 5020 (ankles, waist roll/pitch: parallel
  // linkages), 5020 (shoulders, elbow, wrist roll), 4010 (wrist pitch/yaw).
  constexpr double k7520_14 = 0.010177520, k7520_22 = 0.025101925, k5020 = 0.003609725, k4010 = 0.00425;
  JointArray a{};
  for (int side = 0; side < 2; ++side) {
    const int o = 6 * side;
    const double leg[6] = {k7520_14, k7520_22, k7520_14, k7520_22, 2 * k5020, 2 * k5020};
    for (int i = 0; i < 6; ++i) a[static_cast<std::size_t>(o + i)] = leg[i];
    const double arm[7] = {k5020, k5020, k5020, k5020, k5020, k4010, k4010};
    for (int i = 0; i < 7; ++i) a[static_cast<std::size_t>(15 + 7 * side + i)] = arm[i];
  }
  a[12] = k7520_14;
  a[13] = 2 * k5020;
  a[14] = 2 * k5020;
  return a;
}

const char* site_name(Site s) noexcept {
  switch (s) {
    case Site::kLeftFoot: return "left_foot";
    case Site::kRightFoot: return "right_foot";
    case Site::kLeftKnee: return "left_knee";
    case Site::kRightKnee: return "right_knee";
    case Site::kLeftHand: return "left_hand";
    case Site::kRightHand: return "right_hand";
    case Site::kLeftElbow: return "left_elbow";
    case Site::kRightElbow: return "right_elbow";
    case Site::kPelvis: return "pelvis";
    case Site::kTorso: return "torso";
    case Site::kHead: return "head";
    case Site::kCount: break;
  }
  return "unknown";
}

const char* posture_name(Posture p) noexcept {
  switch (p) {
    case Posture::kProne: return "prone";
    case Posture::kSupine: return "supine";
    case Posture::kSide: return "side";
  }
  return "unknown";
}

std::string default_model_path() { return G1SIM_MODEL_DIR "/g1_29dof.urdf"; }
std::string default_templates_path() { return G1SIM_DATA_DIR "/g1_fallen.txt"; }

// ---------------------------------------------------------------------------------------------
// Template file: see the format in g1sim.hpp.
namespace {
constexpr const char* kTemplateMagic = "g1_fallen_templates";
constexpr const char* kTemplateVersion = "v1";

[[noreturn]] void template_fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error("g1sim: templates '" + path + "' line " + std::to_string(line) + ": " + what);
}
}  // namespace

TemplateSet TemplateSet::load(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error("g1sim: templates file '" + path + "' is not a regular file");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("g1sim: cannot open templates file '" + path + "'");
  return read(in, path);
}

TemplateSet TemplateSet::read(std::istream& in, const std::string& path) {
  TemplateSet set;
  std::string line;
  int lineno = 0;
  long expected = -1;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    if (expected < 0) {
      std::string version;
      if (first != kTemplateMagic || !(ls >> version >> expected) || expected < 0)
        template_fail(path, lineno, std::string("expected header '") + kTemplateMagic + " v1 <count>'");
      if (version != kTemplateVersion) template_fail(path, lineno, "unsupported version '" + version + "'");
      continue;
    }
    FallenTemplate t;
    if (first == "prone") t.posture = Posture::kProne;
    else if (first == "supine") t.posture = Posture::kSupine;
    else if (first == "side") t.posture = Posture::kSide;
    else template_fail(path, lineno, "unknown posture '" + first + "'");
    std::string terrain;
    ls >> terrain;
    bool found = false;
    for (int k = 0; k < unirelo::kNumTerrains; ++k) {
      const auto xi = static_cast<unirelo::Terrain>(k);
      if (terrain == unirelo::terrain_name(xi)) {
        t.made_on = xi;
        found = true;
      }
    }
    if (!found) template_fail(path, lineno, "unknown terrain '" + terrain + "'");
    double v[kNumJoints + 3 + 1 + 3 + 3 + 4];
    constexpr int kCount = static_cast<int>(sizeof(v) / sizeof(v[0]));
    for (int i = 0; i < kCount; ++i)
      if (!(ls >> v[i]) || !std::isfinite(v[i]))
        template_fail(path, lineno, "field " + std::to_string(i + 2) + " missing or not a finite number (need " +
                                        std::to_string(kCount + 2) + " fields)");
    std::string extra;
    if (ls >> extra) template_fail(path, lineno, "trailing field '" + extra + "'");
    // Physical ranges (fields are 1-based on the line: posture, terrain, then v[0] is field 3).
    const auto check = [&](int i, double lo, double hi, const char* what) {
      if (!(v[i] >= lo && v[i] <= hi)) {
        std::ostringstream os;
        os << "field " << i + 3 << " (" << what << ") = " << v[i] << " outside [" << lo << ", " << hi << "]";
        template_fail(path, lineno, os.str());
      }
    };
    for (int i = 0; i < kNumJoints; ++i) check(i, -kTemplateMaxJointAngle, kTemplateMaxJointAngle, "joint angle [rad]");
    for (int i = kNumJoints; i < kNumJoints + 3; ++i) check(i, -1.0 - 1e-3, 1.0 + 1e-3, "gravity direction");
    check(kNumJoints + 3, 0.0, 3.1415927, "theta_rel [rad]");
    for (int i = kNumJoints + 4; i < kNumJoints + 7; ++i) check(i, -kTemplateMaxSpeed, kTemplateMaxSpeed, "v0 [m/s]");
    for (int i = kNumJoints + 7; i < kNumJoints + 10; ++i)
      check(i, -kTemplateMaxAngularSpeed, kTemplateMaxAngularSpeed, "w0 [rad/s]");
    const double gnorm = std::sqrt(v[kNumJoints] * v[kNumJoints] + v[kNumJoints + 1] * v[kNumJoints + 1] +
                                   v[kNumJoints + 2] * v[kNumJoints + 2]);
    if (std::abs(gnorm - 1) > 1e-3) template_fail(path, lineno, "gravity direction g_b has norm " + std::to_string(gnorm) + ", not 1");
    int o = 0;
    for (int i = 0; i < kNumJoints; ++i) t.q[static_cast<std::size_t>(i)] = v[o++];
    t.g_b = Eigen::Vector3d(v[o], v[o + 1], v[o + 2]);
    o += 3;
    t.theta_rel = v[o++];
    t.v0 = Eigen::Vector3d(v[o], v[o + 1], v[o + 2]);
    o += 3;
    t.w0 = Eigen::Vector3d(v[o], v[o + 1], v[o + 2]);
    o += 3;
    Eigen::Quaterniond q(v[o], v[o + 1], v[o + 2], v[o + 3]);
    if (std::abs(q.norm() - 1) > 1e-3)
      template_fail(path, lineno, "orientation quaternion has norm " + std::to_string(q.norm()) + ", not 1");
    t.quat_WB = q.normalized();
    set.items.push_back(t);
  }
  if (expected < 0) template_fail(path, lineno, "missing header");
  if (static_cast<long>(set.items.size()) != expected)
    template_fail(path, lineno, "header announces " + std::to_string(expected) + " templates, file has " +
                                    std::to_string(set.items.size()));
  return set;
}

void TemplateSet::save(const std::string& path, const std::string& header_comment) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("g1sim: cannot write templates file '" + path + "'");
  out << "# G1 fallen-pose templates psi_j = [q, g_b, theta_rel, v0, w0] (+ orientation, posture, terrain).\n"
         "# Fields per line: posture terrain q0..q28 [rad] g_b(3) theta_rel [rad] v0(3) [m/s] w0(3) [rad/s]\n"
         "#   quat_WB(w x y z) (world orientation of the pelvis when captured on `terrain`).\n";
  if (!header_comment.empty()) {
    std::istringstream hs(header_comment);
    std::string l;
    while (std::getline(hs, l)) out << "# " << l << "\n";
  }
  out << kTemplateMagic << " " << kTemplateVersion << " " << items.size() << "\n";
  out << std::setprecision(9);
  for (const auto& t : items) {
    out << posture_name(t.posture) << " " << unirelo::terrain_name(t.made_on);
    for (double x : t.q) out << " " << x;
    out << " " << t.g_b.x() << " " << t.g_b.y() << " " << t.g_b.z() << " " << t.theta_rel;
    out << " " << t.v0.x() << " " << t.v0.y() << " " << t.v0.z();
    out << " " << t.w0.x() << " " << t.w0.y() << " " << t.w0.z();
    out << " " << t.quat_WB.w() << " " << t.quat_WB.x() << " " << t.quat_WB.y() << " " << t.quat_WB.z() << "\n";
  }
}

}  // namespace g1sim
