// Tests for unirelo/gates.hpp: Eq. (2) by hand and against long-double evaluation, simplex property
// over a dense grid and hostile input, dg/dα vs central differences, argmax/tie rule by brute force.
#include "unirelo/gates.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

namespace unirelo {
namespace {

template <typename Scalar>
class GatesTest : public ::testing::Test {
 protected:
  // Relative accuracy expected of a handful of arithmetic operations.
  static Scalar tol() { return Scalar(16) * std::numeric_limits<Scalar>::epsilon(); }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(GatesTest, Scalars);

// Independent reference: Eq. (2) exactly as printed, in long double with Z = 1 + 2α(1-α).
Vec3<long double> gates_reference(long double a) {
  const long double z = 1.0L + 2.0L * a * (1.0L - a);
  return Vec3<long double>((1.0L - a) * (1.0L - a) / z, 4.0L * a * (1.0L - a) / z, a * a / z);
}

TYPED_TEST(GatesTest, HandValues) {
  using S = TypeParam;
  const S t = this->tol();
  const Vec3<S> g0 = gates(S(0));
  EXPECT_EQ(g0, Vec3<S>(S(1), S(0), S(0)));
  const Vec3<S> g1 = gates(S(1));
  EXPECT_EQ(g1, Vec3<S>(S(0), S(0), S(1)));
  // α = 1/2: numerators 1/4, 1, 1/4, Z = 3/2 → [1/6, 2/3, 1/6].
  const Vec3<S> gh = gates(S(0.5));
  EXPECT_NEAR(gh[0], S(1) / S(6), t);
  EXPECT_NEAR(gh[1], S(2) / S(3), t);
  EXPECT_NEAR(gh[2], S(1) / S(6), t);
  // α = 1/4: numerators 9/16, 12/16, 1/16, Z = 22/16 → [9/22, 12/22, 1/22].
  const Vec3<S> gq = gates(S(0.25));
  EXPECT_NEAR(gq[0], S(9) / S(22), t);
  EXPECT_NEAR(gq[1], S(12) / S(22), t);
  EXPECT_NEAR(gq[2], S(1) / S(22), t);
}

TYPED_TEST(GatesTest, RandomAgainstLongDouble) {
  using S = TypeParam;
  std::mt19937 rng(20240501u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const S a = static_cast<S>(u(rng));
    const Vec3<S> g = gates(a);
    const Vec3<long double> r = gates_reference(static_cast<long double>(a));
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(static_cast<long double>(g[i]) - r[i]), static_cast<long double>(this->tol())) << "a=" << a;
    }
  }
}

TYPED_TEST(GatesTest, SimplexOverDenseGridAndHostileInput) {
  using S = TypeParam;
  const S inf = std::numeric_limits<S>::infinity();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  auto check = [&](S a) {
    const Vec3<S> g = gates(a);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::isfinite(g[i])) << a;
      EXPECT_GE(g[i], S(0)) << a;
      EXPECT_LE(g[i], S(1)) << a;
    }
    EXPECT_NEAR(g.sum(), S(1), this->tol()) << a;
  };
  for (int k = -2000; k <= 12000; ++k) check(static_cast<S>(k) / S(10000));
  for (S a : {inf, -inf, nan, std::numeric_limits<S>::max(), std::numeric_limits<S>::lowest(),
              std::numeric_limits<S>::denorm_min(), -std::numeric_limits<S>::denorm_min(), S(1e30)}) {
    check(a);
  }
  // Documented saturation and NaN rule.
  EXPECT_EQ(gates(inf), gates(S(1)));
  EXPECT_EQ(gates(S(1e30)), gates(S(1)));
  EXPECT_EQ(gates(-inf), gates(S(0)));
  EXPECT_EQ(gates(S(-3)), gates(S(0)));
  EXPECT_EQ(gates(nan), Vec3<S>(S(1), S(0), S(0)));
}

TYPED_TEST(GatesTest, DerivativeMatchesCentralDifferences) {
  using S = TypeParam;
  // Evaluate the FD in double whatever S is: the quantity under test is gates_derivative<S>.
  const double h = 1e-6;
  const double fd_tol = std::is_same<S, float>::value ? 2e-5 : 1e-7;
  for (int k = 1; k < 200; ++k) {
    const double a = k / 200.0;
    const Vec3<double> fd = (gates(a + h) - gates(a - h)) / (2.0 * h);
    const Vec3<S> d = gates_derivative(static_cast<S>(a));
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(static_cast<double>(d[i]), fd[i], fd_tol) << a;
    }
    EXPECT_NEAR(d.sum(), S(0), this->tol() * S(8));
  }
  // Hand value at α = 1/2: Z = 3/2, Z' = 0; n' = [-1, 0, 1] → dg = [-2/3, 0, 2/3].
  const Vec3<S> dh = gates_derivative(S(0.5));
  EXPECT_NEAR(dh[0], S(-2) / S(3), this->tol());
  EXPECT_NEAR(dh[1], S(0), this->tol());
  EXPECT_NEAR(dh[2], S(2) / S(3), this->tol());
  // Zero outside the open interval.
  for (S a : {S(0), S(1), S(-0.5), S(2), std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity()}) {
    EXPECT_EQ(gates_derivative(a), Vec3<S>::Zero()) << a;
  }
}

TYPED_TEST(GatesTest, DominantBranchBruteForceAndTies) {
  using S = TypeParam;
  for (int k = -100; k <= 1100; ++k) {
    const S a = static_cast<S>(k) / S(1000);
    const Vec3<S> g = gates(a);
    int best = 0;  // brute-force argmax, lower index on ties
    for (int i = 1; i < 3; ++i) {
      if (g[i] > g[best]) best = i;
    }
    EXPECT_EQ(dominant_branch(a), best) << a;
    // Analytic regions, away from the tie points.
    const double ad = static_cast<double>(a);
    if (std::abs(ad - 0.2) > 1e-4 && std::abs(ad - 0.8) > 1e-4) {
      const int expect = ad <= 0.2 ? 0 : (ad <= 0.8 ? 1 : 2);
      EXPECT_EQ(dominant_branch(a), expect) << a;
    }
    const Vec3<S> hg = hard_gates(a);
    EXPECT_EQ(hg.sum(), S(1));
    EXPECT_EQ(hg[best], S(1));
  }
  // At the analytic ties the two tied gates are equal to 16/33 and the result is one of them.
  const Vec3<S> t1 = gates(S(0.2));
  EXPECT_NEAR(t1[0], S(16) / S(33), this->tol());
  EXPECT_NEAR(t1[1], S(16) / S(33), this->tol());
  EXPECT_NEAR(t1[2], S(1) / S(33), this->tol());
  const int b1 = dominant_branch(S(0.2));
  EXPECT_TRUE(b1 == 0 || b1 == 1);
  const int b2 = dominant_branch(S(0.8));
  EXPECT_TRUE(b2 == 1 || b2 == 2);
  // Exact ties of the computed gates near 1/5 and 4/5 must resolve to the lower index. Scan a few
  // hundred representable α around each tie point and count the exact ties met.
  int exact_ties = 0;
  for (const S centre : {S(0.2), S(0.8)}) {
    S a = centre;
    for (int k = 0; k < 300; ++k) a = std::nextafter(a, S(0));
    for (int k = 0; k < 600; ++k, a = std::nextafter(a, S(1))) {
      const Vec3<S> g = gates(a);
      if (g[0] == g[1] && g[0] > g[2]) {
        ++exact_ties;
        EXPECT_EQ(dominant_branch(a), 0) << a;
      }
      if (g[1] == g[2] && g[1] > g[0]) {
        ++exact_ties;
        EXPECT_EQ(dominant_branch(a), 1) << a;
      }
    }
  }
  EXPECT_GT(exact_ties, 0) << "no exact tie met; the tie rule went untested";
  EXPECT_EQ(dominant_branch(S(0)), 0);
  EXPECT_EQ(dominant_branch(S(1)), 2);
  EXPECT_EQ(dominant_branch(std::numeric_limits<S>::quiet_NaN()), 0);
}

TYPED_TEST(GatesTest, GateWeightsModes) {
  using S = TypeParam;
  for (int k = 0; k <= 100; ++k) {
    const S a = static_cast<S>(k) / S(100);
    EXPECT_EQ(gate_weights(a, GateMode::kContinuous), gates(a));
    EXPECT_EQ(gate_weights(a, GateMode::kHard), hard_gates(a));
    EXPECT_EQ(gate_weights(a, GateMode::kSingle), Vec3<S>(S(1), S(0), S(0)));
  }
  EXPECT_EQ(branch_horizon(GateMode::kContinuous, 0), 1);
  EXPECT_EQ(branch_horizon(GateMode::kHard, 1), 5);
  EXPECT_EQ(branch_horizon(GateMode::kContinuous, 2), 10);
  EXPECT_EQ(branch_horizon(GateMode::kSingle, 0), kSingleBranchHorizon);
  EXPECT_EQ(branch_horizon(GateMode::kSingle, 1), 0);
  EXPECT_EQ(branch_horizon(GateMode::kContinuous, 3), 0);
  EXPECT_EQ(kBranchHorizon[0], 1);
  EXPECT_EQ(kBranchHorizon[1], 5);
  EXPECT_EQ(kBranchHorizon[2], 10);
}

TYPED_TEST(GatesTest, ContinuousGatesHaveNoJumps) {
  // The paper's point against hard routing: the continuous gates are Lipschitz (|dg/dα| ≤ 4 here),
  // while the hard gates jump by 1 at the routing boundaries.
  using S = TypeParam;
  const int n = 10000;
  S max_step = S(0);
  for (int k = 0; k < n; ++k) {
    const S a0 = static_cast<S>(k) / S(n), a1 = static_cast<S>(k + 1) / S(n);
    max_step = std::max(max_step, (gates(a1) - gates(a0)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(max_step, S(4.5) / S(n));
  EXPECT_EQ((hard_gates(S(0.19)) - hard_gates(S(0.21))).cwiseAbs().maxCoeff(), S(1));
}

}  // namespace
}  // namespace unirelo
