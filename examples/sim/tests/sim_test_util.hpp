// sim_test_util.hpp — helpers shared by the g1sim tests.
#pragma once

#include <vector>

#include "g1sim/g1sim.hpp"

namespace g1sim::test {

/// A deliberately simple standing "policy" for the tests: hold standing_pose(xi) and move both
/// ankles (pitch and roll) in proportion to the horizontal offset and velocity of the CoM from the
/// sole centre (an ankle strategy). Under PD alone the default gains cannot hold the G1 upright: the
/// ankle stiffness 2 x 40 N m/rad is below the gravitational stiffness m g l ≈ 230 N m/rad.
inline void balance_action(const EnvSignals& s, unirelo::Terrain xi, float* a, double action_scale = 0.25) {
  const JointArray q = standing_pose(xi, 0), qd = default_pose();
  Eigen::Vector3d sole = Eigen::Vector3d::Zero();
  for (const auto& c : s.p_WFc) sole += c / 8.0;
  const double ex = s.p_WC.x() - sole.x(), ey = s.p_WC.y() - sole.y();
  constexpr double k = 15.0, kv = 4.5;
  for (int j = 0; j < kNumJoints; ++j) a[j] = static_cast<float>((q[static_cast<std::size_t>(j)] - qd[static_cast<std::size_t>(j)]) / action_scale);
  for (int j : {4, 10}) a[j] += static_cast<float>((k * ex + kv * s.v_WC.x()) / action_scale);
  for (int j : {5, 11}) a[j] += static_cast<float>((-k * ey - kv * s.v_WC.y()) / action_scale);
}

/// A config with domain randomization off and one thread (the nominal model).
inline SimConfig nominal_config(int num_envs = 1) {
  SimConfig c;
  c.num_envs = num_envs;
  c.num_threads = 1;
  c.dr.enabled = false;
  c.log_blowups = false;
  return c;
}

}  // namespace g1sim::test
