// model_test.cpp — the authored G1 model against the figures, URDF error reporting, template files.
#include <gtest/gtest.h>

#include <stdlib.h>  // mkdtemp

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "g1sim/physics.hpp"
#include "model.hpp"
#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using unirelo::Terrain;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// This process's own temp directory (mkdtemp), so concurrent test runs never share files.
const std::string& test_tmp() {
  static const std::string dir = [] {
    std::string t = testing::TempDir() + "/unirelo_sim_model_test_XXXXXX";
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + t);
    return t;
  }();
  return dir;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = test_tmp() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// Message of the exception VecEnv throws for a model file.
std::string load_error(const std::string& urdf_text, const std::string& name) {
  SimConfig c = test::nominal_config();
  c.model_path = write_temp(name, urdf_text);
  try {
    VecEnv env(c);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(G1Model, TotalMassMatchesFigures) {
  VecEnv env(test::nominal_config());
  EXPECT_NEAR(env.model_mass(), 33.341142, 1e-6);  // figures: total_mass_kg
  EXPECT_NEAR(env.signals(0).mass, 33.341142, 1e-6);
}

TEST(G1Model, ZeroPoseKinematicsMatchFigures) {
  // figures checks_q0: pelvis at (0, 0, 0.793), identity, q = 0: CoM in pelvis frame and foot sphere
  // centres (the corners are the sphere bottoms, 5 mm lower).
  VecEnv env(test::nominal_config());
  FallenTemplate psi;
  psi.q.fill(0);
  env.reset_from_template(0, ResetSpec{}, psi, 0.2);
  const auto& s = env.signals(0);
  const Eigen::Vector3d c_B = s.quat_WB.inverse() * (s.p_WC - s.p_WB);
  EXPECT_NEAR(c_B.x(), 0.02033, 2e-5);
  EXPECT_NEAR(c_B.y(), 8.226e-05, 2e-6);
  EXPECT_NEAR(c_B.z(), -0.08867, 2e-5);
  const double left[4][2] = {{-0.05, 0.1435}, {-0.05, 0.09351}, {0.12, 0.1485}, {0.12, 0.08851}};
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p = s.p_WFc[static_cast<std::size_t>(c)] - s.p_WB;
    const double y = c < 4 ? left[c][1] : -left[c % 4 == 0 ? 1 : c % 4 == 1 ? 0 : c % 4 == 2 ? 3 : 2][1];
    EXPECT_NEAR(p.x(), left[c % 4][0], 1e-4) << c;
    EXPECT_NEAR(p.y(), y, 1e-4) << c;
    EXPECT_NEAR(p.z(), 0.006136 - 0.793 - 0.005, 1e-5) << c;
  }
}

// The slope rotation against the rotation written out by hand: R_WT = R_y(−θ) =
// [[cos θ, 0, −sin θ], [0, 1, 0], [sin θ, 0, cos θ]] with cos/sin of 10° and 15° to 17 digits.
TEST(G1Terrain, SlopeRotationMatchesTheHandWrittenMatrix) {
  struct Case { Terrain xi; double c, s; };
  for (const Case& k : {Case{Terrain::kFlat, 1, 0}, Case{Terrain::kGravel, 1, 0},
                        Case{Terrain::kSlope10, 0.98480775301220806, 0.17364817766693033},
                        Case{Terrain::kSlope15, 0.96592582628906829, 0.25881904510252074}}) {
    Eigen::Matrix3d hand;
    hand << k.c, 0, -k.s,  //
        0, 1, 0,           //
        k.s, 0, k.c;
    const Eigen::Matrix3d R = slope_rotation(k.xi).toRotationMatrix();
    EXPECT_LT((R - hand).cwiseAbs().maxCoeff(), 1e-15) << static_cast<int>(k.xi);
    // z_T is the surface normal (−sin θ, 0, cos θ); x_T = (cos θ, 0, sin θ) lies in z = tan θ · x.
    EXPECT_NEAR(R.col(0).z(), std::tan(slope_angle(k.xi)) * R.col(0).x(), 1e-15);
    EXPECT_NEAR(R.col(2).x(), -k.s, 1e-15);
    // The terrain geometry's frame is this rotation, bit for bit; the quaternion form rotates alike.
    TerrainGeometry g;
    g.set_kind(k.xi);
    EXPECT_TRUE(g.R_WT() == R);
    EXPECT_LT((Eigen::Quaterniond(slope_rotation(k.xi)) * Eigen::Vector3d::UnitZ() - hand.col(2)).norm(), 1e-15);
    if (k.xi != Terrain::kGravel) {
      EXPECT_LT((g.normal(0.3, -0.2) - hand.col(2)).norm(), 1e-15);
    }
  }
}

// The armature both engines use: max(armature_j, armature_floor · kd_j · dt), computed by hand.
TEST(G1Model, EffectiveArmatureIsTheLargerOfTableAndFloor) {
  SimConfig c;
  c.dt = 0.005;
  c.armature_floor = 1.0;
  c.armature[0] = 0.02;
  c.gains.kd[0] = 2;   // floor 1 · 2 · 0.005 = 0.01 < 0.02: the table value
  c.armature[19] = 0.001;
  c.gains.kd[19] = 1;  // floor 0.005 > 0.001: the floor
  EXPECT_DOUBLE_EQ(effective_armature(c, 0), 0.02);
  EXPECT_DOUBLE_EQ(effective_armature(c, 19), 0.005);
  c.armature_floor = 3.0;  // 3 · 2 · 0.005 = 0.03 > 0.02
  EXPECT_DOUBLE_EQ(effective_armature(c, 0), 0.03);
  c.armature_floor = 0.0;  // no floor: the table
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(effective_armature(c, j), c.armature[static_cast<std::size_t>(j)]);
}

// One joint-name table (g1_common/joint_names.hpp) in motor order: the knees are joints 3 and 9,
// the waist 12-14, every name unique and a URDF joint.
TEST(G1Model, JointNamesInMotorOrder) {
  const auto& n = joint_names();
  EXPECT_STREQ(n[0], "left_hip_pitch_joint");
  EXPECT_STREQ(n[3], "left_knee_joint");
  EXPECT_STREQ(n[9], "right_knee_joint");
  EXPECT_STREQ(n[12], "waist_yaw_joint");
  EXPECT_STREQ(n[28], "right_wrist_yaw_joint");
  const auto model = detail::load_model(default_model_path());
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(model.bodies[static_cast<std::size_t>(j + 1)].joint_name, n[static_cast<std::size_t>(j)]) << j;
    for (int k = 0; k < j; ++k) EXPECT_STRNE(n[static_cast<std::size_t>(j)], n[static_cast<std::size_t>(k)]);
  }
}

TEST(G1Model, JointLimitsAndSoftLimits) {
  VecEnv env(test::nominal_config());
  const auto& s = env.signals(0);
  // knee (3): URDF [-0.087267, 2.8798] -> soft 0.9 about the centre.
  const double mid = 0.5 * (-0.087267 + 2.8798), half = 0.5 * (2.8798 + 0.087267);
  EXPECT_NEAR(s.q_lower[3], mid - 0.9 * half, 1e-9);
  EXPECT_NEAR(s.q_upper[3], mid + 0.9 * half, 1e-9);
  EXPECT_EQ(s.lib.q, s.q.data());
  EXPECT_EQ(s.lib.num_joints, kNumJoints);
}

TEST(G1Model, BadUrdfNamesTheElement) {
  const std::string good = read_file(default_model_path());
  ASSERT_FALSE(good.empty());
  {  // missing <limit> on the left knee
    std::string t = good;
    const auto j = t.find("<joint name=\"left_knee_joint\"");
    const auto a = t.find("<limit", j), b = t.find("/>", a);
    t.erase(a, b + 2 - a);
    const std::string msg = load_error(t, "no_limit.urdf");
    EXPECT_NE(msg.find("left_knee_joint"), std::string::npos) << msg;
  }
  {  // mesh collision on the pelvis
    std::string t = good;
    const auto a = t.find("<box"), b = t.find("/>", a);
    t.replace(a, b + 2 - a, "<mesh filename=\"pelvis.stl\"/>");
    const std::string msg = load_error(t, "mesh.urdf");
    EXPECT_NE(msg.find("pelvis"), std::string::npos) << msg;
    EXPECT_NE(msg.find("mesh"), std::string::npos) << msg;
  }
  {  // negative mass of the left knee link
    std::string t = good;
    const auto l = t.find("<link name=\"left_knee_link\"");
    const auto a = t.find("<mass value=\"", l) + 13, b = t.find("\"", a);
    t.replace(a, b - a, "-1.0");
    const std::string msg = load_error(t, "neg_mass.urdf");
    EXPECT_NE(msg.find("left_knee_link"), std::string::npos) << msg;
  }
  {  // a motor joint renamed
    std::string t = good;
    const auto a = t.find("right_elbow_joint");
    t.replace(a, 17, "right_elbow_jnt");
    const std::string msg = load_error(t, "renamed.urdf");
    EXPECT_NE(msg.find("right_elbow_joint"), std::string::npos) << msg;
  }
  {  // broken XML
    const std::string msg = load_error(good.substr(0, good.size() / 2), "truncated.urdf");
    EXPECT_NE(msg.find("parse"), std::string::npos) << msg;
  }
  {  // missing file
    const std::string msg = load_error("", "");
    EXPECT_FALSE(msg.empty());
  }
}

TEST(G1Templates, RoundTripAndErrorsNameTheLine) {
  TemplateSet set;
  for (int k = 0; k < 3; ++k) {
    FallenTemplate t;
    for (int j = 0; j < kNumJoints; ++j) t.q[static_cast<std::size_t>(j)] = 0.01 * j + k;
    t.g_b = Eigen::Vector3d(0.1 * k, 0.2, -0.97).normalized();
    t.theta_rel = 1.2 + 0.5 * k;
    t.v0 = Eigen::Vector3d(0.01, -0.02, 0.03 * k);
    t.w0 = Eigen::Vector3d(-0.1, 0.2, 0.3);
    t.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * k + 0.1, Eigen::Vector3d(1, 2, 3).normalized()));
    t.posture = static_cast<Posture>(k);
    t.made_on = static_cast<unirelo::Terrain>(k + 1);
    set.items.push_back(t);
  }
  const std::string path = test_tmp() + "/tpl.txt";
  set.save(path, "test file");
  const TemplateSet back = TemplateSet::load(path);
  ASSERT_EQ(back.size(), 3);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(back[k].q[static_cast<std::size_t>(j)], set[k].q[static_cast<std::size_t>(j)], 1e-8);
    EXPECT_NEAR((back[k].g_b - set[k].g_b).norm(), 0, 1e-8);
    EXPECT_NEAR(back[k].theta_rel, set[k].theta_rel, 1e-8);
    EXPECT_NEAR(back[k].quat_WB.angularDistance(set[k].quat_WB), 0, 1e-7);
    EXPECT_EQ(back[k].posture, set[k].posture);
    EXPECT_EQ(back[k].made_on, set[k].made_on);
  }
  // Corrupt one field of the second template: the message names its line.
  std::string text = read_file(path);
  std::istringstream in(text);
  std::string line, out;
  int lineno = 0, target = 0, templates_seen = -1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.rfind("g1_fallen_templates", 0) == 0) templates_seen = 0;
    else if (templates_seen >= 0 && !line.empty() && line[0] != '#' && ++templates_seen == 2) {
      target = lineno;
      line = line.substr(0, line.find(' ', line.find(' ') + 1)) + " abc";
    }
    out += line + "\n";
  }
  const std::string bad = write_temp("bad_tpl.txt", out);
  try {
    (void)TemplateSet::load(bad);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line " + std::to_string(target)), std::string::npos) << e.what();
  }
  // Wrong count in the header.
  std::string wrong = text;
  wrong.replace(wrong.find("v1 3"), 4, "v1 4");
  EXPECT_THROW((void)TemplateSet::load(write_temp("count_tpl.txt", wrong)), std::runtime_error);
}

TEST(G1Templates, ShippedFileLoadsAndIsBalanced) {
  const TemplateSet set = TemplateSet::load(default_templates_path());
  ASSERT_GE(set.size(), 24);
  int posture[3] = {}, terrain[4] = {};
  for (const auto& t : set.items) {
    ++posture[static_cast<int>(t.posture)];
    ++terrain[static_cast<int>(t.made_on)];
    EXPECT_NEAR(t.g_b.norm(), 1.0, 1e-6);
    EXPECT_GT(t.theta_rel, 1.0);  // lying: base z at least ~57° away from the normal
  }
  for (int p : posture) EXPECT_GE(p, set.size() / 6);
  for (int k : terrain) EXPECT_GE(k, 1);
}

TEST(G1Templates, AbsurdNumbersAreRejectedWithLineFieldAndValue) {
  TemplateSet set;
  set.items.push_back(FallenTemplate{});
  set.items[0].theta_rel = 1.5;
  const std::string path = write_temp("range_tpl.txt", "");
  set.save(path);
  const std::string text = read_file(path);
  const auto header_line = [&] {
    int n = 0;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) {
      ++n;
      if (l.rfind("g1_fallen_templates", 0) == 0) return n;
    }
    return -1;
  }();
  ASSERT_GT(header_line, 0);
  const std::string row_line = std::to_string(header_line + 1);
  // replaces field `field` (1-based: posture = 1, terrain = 2, q0 = 3, ...) of the template row
  const auto with_field = [&](int field, const std::string& value) {
    const auto row = text.find('\n', text.find("g1_fallen_templates")) + 1;
    std::string out = text;
    std::size_t a = row;
    for (int f = 1; f < field; ++f) a = out.find(' ', a) + 1;
    const std::size_t b = out.find_first_of(" \n", a);
    out.replace(a, b - a, value);
    return write_temp("range_tpl_bad.txt", out);
  };
  const auto error_of = [](const std::string& p) -> std::string {
    try {
      (void)TemplateSet::load(p);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string pre = "g1sim: templates '" + test_tmp() + "/range_tpl_bad.txt' line " + row_line + ": ";
  EXPECT_EQ(error_of(with_field(3, "100")), pre + "field 3 (joint angle [rad]) = 100 outside [-3.14159, 3.14159]");
  EXPECT_EQ(error_of(with_field(36, "1e6")), pre + "field 36 (v0 [m/s]) = 1e+06 outside [-10, 10]");
  EXPECT_EQ(error_of(with_field(41, "-60")), pre + "field 41 (w0 [rad/s]) = -60 outside [-50, 50]");
  EXPECT_EQ(error_of(with_field(35, "4")), pre + "field 35 (theta_rel [rad]) = 4 outside [0, 3.14159]");
  EXPECT_EQ(error_of(with_field(32, "0.5")), pre + "gravity direction g_b has norm 1.118034, not 1");
  EXPECT_EQ(error_of(with_field(3, "3.1")), "(no error)");
  EXPECT_EQ(error_of(test_tmp()), "g1sim: templates file '" + test_tmp() + "' is not a regular file");
}

}  // namespace
