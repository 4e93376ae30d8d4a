// Tests for unirelo/terms.hpp: regularization terms (Table I rows 5-9) vs hand-computed and
// brute-force sums, nullptr / zero-joint handling, and Eq. (1).
#include "unirelo/terms.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <limits>
#include <random>
#include <vector>


#include "common/counting_new.hpp"

namespace unirelo {
namespace {

template <typename Scalar>
class TermsTest : public ::testing::Test {
 protected:
  static Scalar tol() { return Scalar(64) * std::numeric_limits<Scalar>::epsilon(); }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(TermsTest, Scalars);

TYPED_TEST(TermsTest, TableIDefaults) {
  using S = TypeParam;
  const RegParams<S> p;
  EXPECT_EQ(p.w_action_rate, S(0.015));
  EXPECT_EQ(p.w_joint_vel, S(2.5e-7));
  EXPECT_EQ(p.w_torque, S(2.5e-6));
  EXPECT_EQ(p.w_joint_limit, S(100));
  EXPECT_EQ(p.w_collision, S(1));
}

TYPED_TEST(TermsTest, SmallVectorsByHand) {
  using S = TypeParam;
  const S a[3] = {S(0.5), S(-1), S(2)};
  const S a_prev[3] = {S(0), S(-1), S(1)};       // Δa = (0.5, 0, 1) → 1.25
  const S qd[3] = {S(1), S(-2), S(3)};           // 14
  const S tau[3] = {S(10), S(0), S(-20)};        // 500
  const S q[3] = {S(1.2), S(-0.5), S(0)};
  const S lo[3] = {S(-1), S(-0.3), S(-1)};       // joint 1 under by 0.2
  const S up[3] = {S(1), S(1), S(1)};            // joint 0 over by 0.2 → Σ = 0.4
  StepSignals<S> s;
  s.num_joints = 3;
  s.action = a;
  s.prev_action = a_prev;
  s.qd = qd;
  s.tau = tau;
  s.q = q;
  s.q_lower = lo;
  s.q_upper = up;
  s.num_undesired_contacts = 2;
  RegParams<S> p;
  p.w_action_rate = S(2);
  p.w_joint_vel = S(3);
  p.w_torque = S(0.01);
  p.w_joint_limit = S(10);
  p.w_collision = S(0.5);
  const RegTerms<S> t = regularization(s, p);
  const S tl = this->tol();
  EXPECT_NEAR(t.action_rate, S(2.5), S(4) * tl);
  EXPECT_NEAR(t.joint_vel, S(42), S(64) * tl);
  EXPECT_NEAR(t.torque, S(5), S(16) * tl);
  EXPECT_NEAR(t.joint_limit, S(4), S(16) * tl);
  EXPECT_EQ(t.collision, S(1));
  EXPECT_NEAR(t.total, S(2.5 + 42 + 5 + 4 + 1), S(256) * tl);
  // Missing arrays → those terms 0; zero joints → only the collision term.
  s.prev_action = nullptr;
  s.q_lower = nullptr;
  const RegTerms<S> t2 = regularization(s, p);
  EXPECT_EQ(t2.action_rate, S(0));
  EXPECT_EQ(t2.joint_limit, S(0));
  EXPECT_NEAR(t2.joint_vel, S(42), S(64) * tl);
  StepSignals<S> empty;
  empty.num_undesired_contacts = 3;
  const RegTerms<S> t3 = regularization(empty, RegParams<S>());
  EXPECT_EQ(t3.total, S(3));
  EXPECT_EQ(t3.action_rate + t3.joint_vel + t3.torque + t3.joint_limit, S(0));
  empty.num_undesired_contacts = -1;  // nonsense count is treated as 0
  EXPECT_EQ(regularization(empty, RegParams<S>()).total, S(0));
}

TYPED_TEST(TermsTest, RandomG1SizedAgainstBruteForce) {
  using S = TypeParam;
  const int n = 29;
  std::mt19937 rng(29u);
  std::uniform_real_distribution<double> u(-3.0, 3.0), uqd(-20.0, 20.0), ut(-100.0, 100.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<S> a(n), ap(n), qd(n), tau(n), q(n), lo(n), up(n);
    for (int j = 0; j < n; ++j) {
      a[j] = static_cast<S>(u(rng));
      ap[j] = static_cast<S>(u(rng));
      qd[j] = static_cast<S>(uqd(rng));
      tau[j] = static_cast<S>(ut(rng));
      q[j] = static_cast<S>(u(rng));
      lo[j] = static_cast<S>(-1.5);
      up[j] = static_cast<S>(1.5);
    }
    StepSignals<S> s;
    s.num_joints = n;
    s.action = a.data();
    s.prev_action = ap.data();
    s.qd = qd.data();
    s.tau = tau.data();
    s.q = q.data();
    s.q_lower = lo.data();
    s.q_upper = up.data();
    s.num_undesired_contacts = trial % 4;
    const RegParams<S> p;
    double da = 0, v = 0, t = 0, l = 0;
    for (int j = 0; j < n; ++j) {
      const double d = static_cast<double>(a[j]) - static_cast<double>(ap[j]);
      da += d * d;
      v += static_cast<double>(qd[j]) * static_cast<double>(qd[j]);
      t += static_cast<double>(tau[j]) * static_cast<double>(tau[j]);
      const double qj = static_cast<double>(q[j]);
      if (qj > 1.5) l += qj - 1.5;
      if (qj < -1.5) l += -1.5 - qj;
    }
    const RegTerms<S> r = regularization(s, p);
    EXPECT_NEAR(static_cast<double>(r.action_rate), 0.015 * da, 1e-5 * (1 + 0.015 * da));
    EXPECT_NEAR(static_cast<double>(r.joint_vel), 2.5e-7 * v, 1e-5 * (1 + 2.5e-7 * v));
    EXPECT_NEAR(static_cast<double>(r.torque), 2.5e-6 * t, 1e-5 * (1 + 2.5e-6 * t));
    EXPECT_NEAR(static_cast<double>(r.joint_limit), 100 * l, 1e-4 * (1 + 100 * l));
    EXPECT_EQ(r.collision, static_cast<S>(trial % 4));
    EXPECT_GE(r.total, S(0));
    EXPECT_NEAR(r.total, r.action_rate + r.joint_vel + r.torque + r.joint_limit + r.collision, this->tol() * (S(1) + r.total));
  }
}

TYPED_TEST(TermsTest, RegularizationDoesNotAllocate) {
  using S = TypeParam;
  std::vector<S> v(29, S(0.3)), lo(29, S(-0.1)), up(29, S(0.1));
  StepSignals<S> s;
  s.num_joints = 29;
  s.action = s.prev_action = s.qd = s.tau = s.q = v.data();
  s.q_lower = lo.data();
  s.q_upper = up.data();
  S acc = S(0);
  const long before = unirelo_test::allocation_count();
  for (int k = 0; k < 100; ++k) acc += regularization(s, RegParams<S>()).total;
  EXPECT_EQ(unirelo_test::allocation_count(), before);
  EXPECT_GT(acc, S(0));
}

TYPED_TEST(TermsTest, NanJointPropagates) {
  using S = TypeParam;
  const S q[1] = {std::numeric_limits<S>::quiet_NaN()};
  const S lo[1] = {S(-1)}, up[1] = {S(1)};
  StepSignals<S> s;
  s.num_joints = 1;
  s.q = q;
  s.q_lower = lo;
  s.q_upper = up;
  EXPECT_TRUE(std::isnan(regularization(s, RegParams<S>()).joint_limit));
}

TYPED_TEST(TermsTest, TotalRewardEq1) {
  using S = TypeParam;
  // 2 + 0.5 + 1.5·0.8 - 0.3 = 3.4
  EXPECT_NEAR(total_reward(S(2), S(0.5), S(1.5), S(0.8), S(0.3)), S(3.4), this->tol());
  EXPECT_EQ(total_reward(S(0), S(0), S(0), S(1), S(0)), S(0));
  EXPECT_EQ(total_reward(S(0), S(0), S(1), S(0), S(2)), S(-2));
}

}  // namespace
}  // namespace unirelo
