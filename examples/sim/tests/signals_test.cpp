// signals_test.cpp — EnvSignals as the one signal struct (a unirelo::StepSignals<double> plus the
// simulator's extras) and the fall rule it carries.
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

#include "sim_test_util.hpp"
#include "unirelo/metrics.hpp"

namespace {

using namespace g1sim;

TEST(G1Signals, OneStructLibraryViewIsTheSameObject) {
  static_assert(std::is_base_of_v<unirelo::StepSignals<double>, EnvSignals>, "EnvSignals is a StepSignals");
  VecEnv env(test::nominal_config());
  std::vector<float> a(kNumJoints, 0.2f);
  env.step(a.data());
  const EnvSignals& s = env.signals(0);
  const unirelo::StepSignals<double>& L = s;
  EXPECT_EQ(&s.lib, &L);
  EXPECT_EQ(L.num_joints, kNumJoints);
  EXPECT_EQ(L.q, s.q.data());
  EXPECT_EQ(L.qd, s.qd.data());
  EXPECT_EQ(L.tau, s.tau.data());
  EXPECT_EQ(L.action, s.action.data());
  EXPECT_EQ(L.prev_action, s.prev_action.data());
  EXPECT_EQ(L.q_lower, s.q_lower.data());
  EXPECT_EQ(L.q_upper, s.q_upper.data());
  EXPECT_EQ(L.num_sites, kNumSites);
  EXPECT_EQ(L.num_corners, 8);
  EXPECT_NEAR((L.R_WB - s.quat_WB.toRotationMatrix()).norm(), 0, 1e-12);
}

TEST(G1Signals, CopiesPointAtTheirOwnJointArrays) {
  VecEnv env(test::nominal_config());
  std::vector<float> a(kNumJoints, -0.1f);
  env.step(a.data());
  EnvSignals copy = env.signals(0);
  EXPECT_EQ(copy.lib.q, copy.q.data());
  EXPECT_EQ(copy.lib.tau, copy.tau.data());
  EXPECT_EQ(copy.lib.q[3], env.signals(0).q[3]);
  EXPECT_EQ(copy.h, env.signals(0).h);
  env.step(a.data());
  EnvSignals assigned;
  assigned = env.signals(0);
  EXPECT_EQ(assigned.lib.qd, assigned.qd.data());
  EXPECT_EQ(assigned.lib.qd[5], env.signals(0).qd[5]);
  EXPECT_NE(copy.q[3], assigned.q[3]);  // the copy kept its own values
}

TEST(G1Signals, FallenIsTheLibrarysFallRule) {
  // EnvSignals::fallen = h < 0.40 or o < 0.5 (unirelo::UprightCondition defaults).
  VecEnv env(test::nominal_config());
  const unirelo::UprightCondition<double> rule;
  auto check = [&](const char* what) {
    const auto& s = env.signals(0);
    EXPECT_EQ(s.fallen, rule.has_fallen(s.h, s.o)) << what << " h " << s.h << " o " << s.o;
  };
  check("standing");
  EXPECT_FALSE(env.signals(0).fallen);
  // Upright but low: the pelvis at 0.38 m counts as fallen (the former sim rule said h < 0.35).
  RobotState x;
  x.q = default_pose();
  x.p_WB = Eigen::Vector3d(0, 0, 0.38);
  env.reset_to_state(0, ResetSpec{}, x, false);
  EXPECT_NEAR(env.signals(0).h, 0.38, 1e-9);
  EXPECT_TRUE(env.signals(0).fallen);
  check("low");
  // High but tilted 70°.
  x.p_WB.z() = 1.0;
  x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(70 * 3.14159265358979 / 180, Eigen::Vector3d::UnitX()));
  env.reset_to_state(0, ResetSpec{}, x, false);
  EXPECT_TRUE(env.signals(0).fallen);
  check("tilted");
  // Either side of the thresholds, 1 mm in height and 1° in tilt: h ≥ 0.40 and o = cos(tilt) ≥ 0.5.
  const double deg = 3.14159265358979 / 180;
  struct Case { double z, tilt; bool fallen; const char* what; };
  for (const Case& c : {Case{0.401, 0, false, "1 mm above h_fall"}, Case{0.399, 0, true, "1 mm below h_fall"},
                        Case{1.0, 59 * deg, false, "59 deg (o = 0.515)"}, Case{1.0, 61 * deg, true, "61 deg (o = 0.485)"}}) {
    x.p_WB = Eigen::Vector3d(0, 0, c.z);
    x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(c.tilt, Eigen::Vector3d::UnitX()));
    env.reset_to_state(0, ResetSpec{}, x, false);
    EXPECT_EQ(env.signals(0).fallen, c.fallen) << c.what;
    check(c.what);
  }
}

}  // namespace
