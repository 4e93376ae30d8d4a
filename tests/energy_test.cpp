// Tests for unirelo/energy.hpp: error vector and energy (Eq. 9) by hand, progress α (Eq. 10):
// range, monotonicity, viable ⇔ α == 1 exactly, hostile input; TCG reward and the potential
// tracker's telescoping property, first-step rules and overflow; the named error inputs.
#include "unirelo/energy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace unirelo {
namespace {

template <typename Scalar>
class EnergyTest : public ::testing::Test {
 protected:
  static Scalar tol() { return Scalar(64) * std::numeric_limits<Scalar>::epsilon(); }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(EnergyTest, Scalars);

// Named inputs of recovery_errors in the order of the error vector (margin, knee, slip, h, o, down).
template <typename S>
unirelo::RecoveryErrorInputs<S> errs(S margin, S knee_err, S slip, S h, S o, S down) {
  unirelo::RecoveryErrorInputs<S> in;
  in.margin = margin;
  in.knee_err = knee_err;
  in.slip = slip;
  in.h = h;
  in.o = o;
  in.down = down;
  return in;
}

TYPED_TEST(EnergyTest, ErrorsAndEnergyByHand) {
  using S = TypeParam;
  EnergyParams<S> p;
  p.validate();
  p.beta << S(1), S(2), S(3), S(4), S(5), S(6);
  p.m_star = S(0.02);
  p.h_star = S(0.7);
  p.o_star = S(0.9);
  // margin -0.03 → deficit 0.05; knee 0.1; slip 0.2; h 0.5 → 0.2; o 0.4 → 0.5; down 0.3 on a slope.
  const auto e = recovery_errors(errs<S>(S(-0.03), S(0.1), S(0.2), S(0.5), S(0.4), S(0.3)), Terrain::kSlope15, p);
  const S t = this->tol();
  EXPECT_NEAR(e[kErrMargin], S(0.05), t);
  EXPECT_NEAR(e[kErrKnee], S(0.1), t);
  EXPECT_NEAR(e[kErrSlip], S(0.2), t);
  EXPECT_NEAR(e[kErrHeight], S(0.2), t);
  EXPECT_NEAR(e[kErrUpright], S(0.5), t);
  EXPECT_NEAR(e[kErrDown], S(0.3), t);
  // E = 0.05 + 0.2 + 0.6 + 0.8 + 2.5 + 1.8 = 5.95
  EXPECT_NEAR(recovery_energy(e, p), S(5.95), S(8) * t);
  // Same state on flat ground / gravel: no downhill entry (χ_ξ = 0), even for NaN drift.
  for (Terrain xi : {Terrain::kFlat, Terrain::kGravel}) {
    const auto ef = recovery_errors(errs<S>(S(-0.03), S(0.1), S(0.2), S(0.5), S(0.4), std::numeric_limits<S>::quiet_NaN()), xi, p);
    EXPECT_EQ(ef[kErrDown], S(0));
    EXPECT_NEAR(recovery_energy(ef, p), S(4.15), S(8) * t);
  }
  EXPECT_NEAR(recovery_errors(errs<S>(S(0), S(0), S(0), S(1), S(1), S(0.25)), Terrain::kSlope10, p)[kErrDown], S(0.25), t);
  // Deficits are one-sided: a state beyond every target has zero error.
  const auto e0 = recovery_errors(errs<S>(S(0.05), S(0), S(0), S(0.8), S(1), S(-0.5)), Terrain::kSlope10, p);
  EXPECT_EQ(e0, (Eigen::Matrix<S, 6, 1>::Zero()));
  // Negative knee/slip inputs are clamped; NaN inputs propagate.
  const auto en = recovery_errors(errs<S>(std::numeric_limits<S>::quiet_NaN(), S(-1), S(-1), S(1), S(1), S(0)), Terrain::kFlat, p);
  EXPECT_TRUE(std::isnan(en[kErrMargin]));
  EXPECT_EQ(en[kErrKnee], S(0));
  EXPECT_EQ(en[kErrSlip], S(0));
  EXPECT_TRUE(std::isnan(recovery_energy(en, p)));
  EXPECT_FALSE(is_viable(recovery_energy(en, p), p));
  EXPECT_EQ(progress(recovery_energy(en, p), p), S(0));
}

TYPED_TEST(EnergyTest, ProgressFormulaRangeAndMonotone) {
  using S = TypeParam;
  EnergyParams<S> p;
  const double denom = static_cast<double>(p.e_norm) - static_cast<double>(p.e_tol) + static_cast<double>(p.eps);
  S prev = S(2);
  for (int k = -100; k <= 6000; ++k) {
    const S e = static_cast<S>(k) / S(1000);
    const S a = progress(e, p);
    EXPECT_GE(a, S(0));
    EXPECT_LE(a, S(1));
    EXPECT_LE(a, prev) << e;  // non-increasing in E
    prev = a;
    const double ref = std::min(1.0, std::max(0.0, 1.0 - std::max(0.0, static_cast<double>(e) - static_cast<double>(p.e_tol)) / denom));
    EXPECT_NEAR(static_cast<double>(a), ref, 8.0 * static_cast<double>(std::numeric_limits<S>::epsilon())) << e;
  }
  // Hand value: E_tol = 0.1, E_norm = 4 → α(2.05) = 1 - 1.95/3.9 = 0.5 (ε negligible).
  EXPECT_NEAR(progress(S(2.05), p), S(0.5), S(1e-5));
  EXPECT_EQ(progress(p.e_norm + S(1), p), S(0));
  EXPECT_EQ(progress(std::numeric_limits<S>::quiet_NaN(), p), S(0));
  EXPECT_EQ(progress(std::numeric_limits<S>::infinity(), p), S(0));
  EXPECT_EQ(progress(-std::numeric_limits<S>::infinity(), p), S(1));
  EXPECT_EQ(progress(std::numeric_limits<S>::max(), p), S(0));
}

TYPED_TEST(EnergyTest, ViableIffProgressIsExactlyOne) {
  using S = TypeParam;
  EnergyParams<S> p;
  auto check = [&](S e) { EXPECT_EQ(is_viable(e, p), progress(e, p) == S(1)) << e; };
  // Dense grid, then every representable energy within 2000 ulps on both sides of E_tol, where
  // 1 - tiny/denominator would round to exactly 1 without the guard.
  for (int k = -1000; k <= 6000; ++k) check(static_cast<S>(k) / S(1000));
  S e = p.e_tol;
  for (int k = 0; k < 2000; ++k) e = std::nextafter(e, S(0));
  for (int k = 0; k < 4000; ++k, e = std::nextafter(e, S(10))) check(e);
  check(std::nextafter(p.e_tol, S(10)));
  EXPECT_LT(progress(std::nextafter(p.e_tol, S(10)), p), S(1));
  EXPECT_TRUE(is_viable(p.e_tol, p));
  EXPECT_FALSE(is_viable(std::nextafter(p.e_tol, S(10)), p));
  // Random parameter sets.
  std::mt19937 rng(99u);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    p.e_tol = static_cast<S>(u(rng));
    p.e_norm = p.e_tol + static_cast<S>(0.01 + u(rng));
    p.validate();
    for (int j = 0; j < 50; ++j) check(static_cast<S>(u(rng) * 2));
    check(p.e_tol);
    check(std::nextafter(p.e_tol, S(100)));
  }
}

TYPED_TEST(EnergyTest, ParamsValidation) {
  using S = TypeParam;
  EnergyParams<S> p;
  EXPECT_NO_THROW(p.validate());
  p.e_norm = p.e_tol;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = EnergyParams<S>();
  p.beta[2] = S(-1);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = EnergyParams<S>();
  p.e_tol = S(-0.1);
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TYPED_TEST(EnergyTest, DefaultsRankG1States) {
  // Sanity of the defaults on stereotyped G1 states: standing is viable (α = 1), lying prone is
  // at α = 0, kneeling/sitting lies in between.
  using S = TypeParam;
  const EnergyParams<S> p;
  const S stand = recovery_energy(recovery_errors(errs<S>(S(0.05), S(0), S(0.01), S(0.76), S(0.99), S(0)), Terrain::kFlat, p), p);
  const S kneel = recovery_energy(recovery_errors(errs<S>(S(-0.05), S(0.2), S(0), S(0.45), S(0.9), S(0)), Terrain::kFlat, p), p);
  const S prone = recovery_energy(recovery_errors(errs<S>(S(-0.4), S(0.5), S(0), S(0.12), S(0.05), S(0)), Terrain::kFlat, p), p);
  EXPECT_EQ(progress(stand, p), S(1));
  EXPECT_GT(progress(kneel, p), S(0));
  EXPECT_LT(progress(kneel, p), S(1));
  EXPECT_EQ(progress(prone, p), S(0));
}

TYPED_TEST(EnergyTest, TcgRewardByHand) {
  using S = TypeParam;
  // 0.5 + 2 (3 - 0.9·2) = 0.5 + 2.4 = 2.9
  EXPECT_NEAR(tcg_reward(S(0.5), S(3), S(2), S(2), S(0.9)), S(2.9), this->tol());
  EXPECT_NEAR(energy_potential(S(3), S(2), S(2), S(0.9)), S(2.4), this->tol());
  EXPECT_EQ(tcg_reward(S(0.5), S(1), S(1), S(0), S(0.99)), S(0.5));
  const TcgParams<S> tp;
  EXPECT_EQ(tp.gamma, S(0.99));
}

TYPED_TEST(EnergyTest, PotentialTelescopesOverAnEpisode) {
  using S = TypeParam;
  std::mt19937 rng(3u);
  std::uniform_real_distribution<double> u(0.0, 8.0);
  PotentialTracker<S> tracker(3);
  const S lambda = S(2);
  for (int episode = 0; episode < 20; ++episode) {
    const int env = episode % 3;
    std::vector<S> energy(1 + 50 + episode);
    for (auto& e : energy) e = static_cast<S>(u(rng));
    tracker.reset(env, energy[0]);
    EXPECT_EQ(tracker.previous(env), energy[0]);
    double sum = 0;
    for (std::size_t t = 1; t < energy.size(); ++t) {
      const S r = tracker.step(env, energy[t], lambda, S(1));
      EXPECT_NEAR(static_cast<double>(r), static_cast<double>(lambda) * (static_cast<double>(energy[t - 1]) - static_cast<double>(energy[t])), 1e-5);
      sum += static_cast<double>(r);
    }
    const double expect = static_cast<double>(lambda) * (static_cast<double>(energy.front()) - static_cast<double>(energy.back()));
    EXPECT_NEAR(sum, expect, 1e-4 * static_cast<double>(energy.size()));
  }
  // With γ < 1 each step is λ(E_prev - γ E_new).
  tracker.reset(0, S(4));
  EXPECT_NEAR(tracker.step(0, S(3), TcgParams<S>{}), S(2) * (S(4) - S(0.99) * S(3)), this->tol() * S(8));
}

TYPED_TEST(EnergyTest, PotentialFirstStepRules) {
  using S = TypeParam;
  PotentialTracker<S> tracker(2);
  EXPECT_EQ(tracker.num_envs(), 2);
  // Fresh tracker: unknown previous energy → first step 0, then normal.
  EXPECT_EQ(tracker.step(1, S(5), S(2), S(1)), S(0));
  EXPECT_EQ(tracker.step(1, S(4), S(2), S(1)), S(2));
  // reset(env) without E0: potential 0 on the first step after reset.
  tracker.reset(1);
  EXPECT_TRUE(std::isnan(tracker.previous(1)));
  EXPECT_EQ(tracker.step(1, S(1), S(2), S(1)), S(0));
  EXPECT_EQ(tracker.step(1, S(0.5), S(2), S(1)), S(1));
  // Non-finite E0 behaves as unknown; non-finite E_new gives 0 and forgets.
  tracker.reset(0, std::numeric_limits<S>::infinity());
  EXPECT_EQ(tracker.step(0, S(3), S(2), S(1)), S(0));
  EXPECT_EQ(tracker.step(0, std::numeric_limits<S>::quiet_NaN(), S(2), S(1)), S(0));
  EXPECT_EQ(tracker.step(0, S(2), S(2), S(1)), S(0));
  EXPECT_EQ(tracker.step(0, S(1), S(2), S(1)), S(2));
  // Envs are independent.
  tracker.reset(1, S(10));
  EXPECT_EQ(tracker.step(0, S(1), S(2), S(1)), S(0));
  EXPECT_EQ(tracker.step(1, S(9), S(2), S(1)), S(2));
  EXPECT_THROW(PotentialTracker<S>(0), std::invalid_argument);
}

TYPED_TEST(EnergyTest, EachNamedInputFeedsItsOwnEntry) {
  // A swapped field would move a value to another entry: set one field at a time away from its
  // zero-error value and check that exactly its entry changes, by the hand-computed amount.
  using S = TypeParam;
  EnergyParams<S> p;
  RecoveryErrorInputs<S> zero;  // an error-free state on a slope
  zero.margin = p.m_star;
  zero.h = p.h_star;
  zero.o = p.o_star;
  ASSERT_EQ(recovery_errors(zero, Terrain::kSlope10, p), (Eigen::Matrix<S, 6, 1>::Zero()));
  const S t = this->tol();
  for (int field = 0; field < 6; ++field) {
    RecoveryErrorInputs<S> in = zero;
    switch (field) {
      case kErrMargin: in.margin = p.m_star - S(0.125); break;
      case kErrKnee: in.knee_err = S(0.125); break;
      case kErrSlip: in.slip = S(0.125); break;
      case kErrHeight: in.h = p.h_star - S(0.125); break;
      case kErrUpright: in.o = p.o_star - S(0.125); break;
      case kErrDown: in.down = S(0.125); break;
    }
    const auto e = recovery_errors(in, Terrain::kSlope10, p);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(e[i], i == field ? S(0.125) : S(0), t) << field << " " << i;
  }
}

TYPED_TEST(EnergyTest, PotentialTrackerNeverReturnsInfinity) {
  // Finite energies whose potential overflows (λ E ≥ max) used to give ±inf; the tracker returns 0
  // for a non-finite potential, like for a non-finite energy, and keeps tracking.
  using S = TypeParam;
  const S big = std::numeric_limits<S>::max();
  PotentialTracker<S> tracker(1);
  tracker.reset(0, big);
  EXPECT_EQ(tracker.step(0, S(0), S(2), S(0.99)), S(0));   // 2·max overflows
  EXPECT_EQ(tracker.previous(0), S(0));
  EXPECT_EQ(tracker.step(0, big, S(2), S(0.99)), S(0));    // 2·(0 − 0.99 max) overflows
  EXPECT_EQ(tracker.previous(0), big);
  EXPECT_EQ(tracker.step(0, S(1), S(2), S(3)), S(0));      // 2·(max − 3·1) overflows
  // A representable result is still returned as is, even from huge energies.
  tracker.reset(0, big);
  EXPECT_EQ(tracker.step(0, big, S(0.5), S(1)), S(0));     // 0.5 (max − max) = 0 exactly
  tracker.reset(0, big / S(4));
  EXPECT_EQ(tracker.step(0, S(0), S(2), S(0.99)), big / S(2));
  // λ or γ non-finite: 0, never NaN or inf.
  tracker.reset(0, S(1));
  EXPECT_EQ(tracker.step(0, S(2), std::numeric_limits<S>::infinity(), S(0.99)), S(0));
  EXPECT_EQ(tracker.step(0, S(2), S(1), std::numeric_limits<S>::quiet_NaN()), S(0));
  EXPECT_EQ(tracker.step(0, S(3), S(1), S(1)), S(-1));     // tracking resumed from E = 2
}

}  // namespace
}  // namespace unirelo
