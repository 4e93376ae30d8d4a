// Tests for unirelo/feasibility.hpp: load criterion, contact redundancy, ζ, knee error, slip,
// downhill drift and R_feas (Eq. 7-8) against hand computations; the scalar R_feas form against the
// signals path (bit for bit) and the paper's formula.
#include "unirelo/feasibility.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using unirelo::FeasibilityParams;
using unirelo::StepSignals;
using unirelo::Terrain;
using unirelo::TangentFrame;
using unirelo::Vec3;

template <typename Scalar>
class FeasibilityTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(FeasibilityTest, Scalars);

template <typename Scalar>
Scalar tol() {
  return std::is_same_v<Scalar, float> ? Scalar(1e-5) : Scalar(1e-12);
}

// A StepSignals at rest with the knees slightly bent.
template <typename Scalar>
StepSignals<Scalar> zeroed() {
  StepSignals<Scalar> s;  // every array is zero by default
  s.knee = {Scalar(0.3), Scalar(0.3)};
  return s;
}

// Slope rising along +x by angle theta: normal (−sin θ, 0, cos θ); downhill tangent −(cos θ, 0, sin θ).
template <typename Scalar>
Vec3<Scalar> slope_normal(double theta) {
  return Vec3<Scalar>(static_cast<Scalar>(-std::sin(theta)), Scalar(0), static_cast<Scalar>(std::cos(theta)));
}

TYPED_TEST(FeasibilityTest, LoadBearingUsesTheNormalComponent) {
  using S = TypeParam;
  const Vec3<S> n = slope_normal<S>(0.2);
  const S fmin(20);
  // Force mostly tangential: large magnitude, small normal component.
  const Vec3<S> t(static_cast<S>(std::cos(0.2)), 0, static_cast<S>(std::sin(0.2)));
  EXPECT_FALSE(unirelo::load_bearing<S>(t * S(500) + n * S(19), n, fmin));
  EXPECT_TRUE(unirelo::load_bearing<S>(t * S(-500) + n * S(21), n, fmin));
  EXPECT_FALSE(unirelo::load_bearing<S>(n * S(-100), n, fmin));  // pulling, not pushing
  EXPECT_FALSE(unirelo::load_bearing<S>(Vec3<S>(std::numeric_limits<S>::quiet_NaN(), 0, 100), n, fmin));
  EXPECT_FALSE(unirelo::load_bearing<S>(Vec3<S>(0, 0, 20), Vec3<S>::UnitZ(), fmin));  // strict >
}

TYPED_TEST(FeasibilityTest, ContactRedundancyCountsLoadedSites) {
  using S = TypeParam;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> f(-60.0, 120.0);
  std::uniform_int_distribution<int> count(-2, 20);
  for (int trial = 0; trial < 1000; ++trial) {
    StepSignals<S> s = zeroed<S>();
    const Vec3<S> n = Vec3<S>(S(0.1), S(-0.2), S(1)).normalized();
    s.num_sites = count(rng);
    for (auto& v : s.f_WS) v = Eigen::Vector3d(f(rng), f(rng), f(rng)).cast<S>();
    int expect = 0;
    for (int j = 0; j < 16; ++j) {
      auto& v = s.f_WS[static_cast<std::size_t>(j)];
      const double fn = double(v.x()) * double(n.x()) + double(v.y()) * double(n.y()) + double(v.z()) * double(n.z());
      if (std::abs(fn - 20.0) < 1e-3) v.setZero();  // too close to call in float: make it clearly unloaded
      else if (j < std::min(std::max(s.num_sites, 0), 16)) expect += fn > 20.0 ? 1 : 0;
    }
    EXPECT_EQ(unirelo::contact_redundancy(s, n, S(20)), expect) << "trial " << trial;
  }
}

TYPED_TEST(FeasibilityTest, SigmoidIsStableAndAccurate) {
  using S = TypeParam;
  for (double x = -60; x <= 60; x += 0.37) {
    const long double ref = 1.0L / (1.0L + std::exp(-static_cast<long double>(static_cast<S>(x))));
    EXPECT_NEAR(static_cast<double>(unirelo::stable_sigmoid(static_cast<S>(x))), static_cast<double>(ref),
                static_cast<double>(ref) * static_cast<double>(tol<S>()) + 1e-300);
    // Symmetry σ(−x) = 1 − σ(x).
    EXPECT_NEAR(unirelo::stable_sigmoid(static_cast<S>(-x)), S(1) - unirelo::stable_sigmoid(static_cast<S>(x)), tol<S>());
  }
  const S big = std::numeric_limits<S>::max();
  const S inf = std::numeric_limits<S>::infinity();
  EXPECT_EQ(unirelo::stable_sigmoid(big), S(1));
  EXPECT_EQ(unirelo::stable_sigmoid(-big), S(0));
  EXPECT_EQ(unirelo::stable_sigmoid(inf), S(1));
  EXPECT_EQ(unirelo::stable_sigmoid(-inf), S(0));
  EXPECT_EQ(unirelo::stable_sigmoid(S(0)), S(0.5));
  EXPECT_TRUE(std::isnan(unirelo::stable_sigmoid(std::numeric_limits<S>::quiet_NaN())));
  // Monotone.
  S prev = S(0);
  for (double x = -100; x <= 100; x += 0.5) {
    const S v = unirelo::stable_sigmoid(static_cast<S>(x));
    EXPECT_GE(v, prev);
    prev = v;
  }
}

TYPED_TEST(FeasibilityTest, ZetaByHand) {
  using S = TypeParam;
  FeasibilityParams<S> p;  // k_h = 20, h_s = 0.5, k_o = 8, o_s = 0.7
  EXPECT_NEAR(unirelo::zeta(S(0.5), S(0.7), p), S(0.5), tol<S>());
  EXPECT_NEAR(unirelo::zeta(S(0.6), S(0.7), p), S(1 / (1 + std::exp(-2.0))), tol<S>());
  EXPECT_NEAR(unirelo::zeta(S(0.5), S(0.2), p), S(1 / (1 + std::exp(4.0))), tol<S>());
  // Standing (h 0.75, o 1): ζ ≈ 1; lying (h 0.1, o 0): ζ ≈ 0.
  EXPECT_GT(unirelo::zeta(S(0.75), S(1), p), S(0.999));
  EXPECT_LT(unirelo::zeta(S(0.1), S(0), p), S(1e-5));
  // Huge arguments are fine.
  EXPECT_EQ(unirelo::zeta(S(1e30), S(1), p), S(1));
  EXPECT_EQ(unirelo::zeta(S(-1e30), S(1), p), S(0));
}

TYPED_TEST(FeasibilityTest, KneeErrorByHand) {
  using S = TypeParam;
  FeasibilityParams<S> p;
  // Deeper flexion on steeper slopes: both bounds non-decreasing flat → gravel → slope10 → slope15.
  for (int i = 1; i < unirelo::kNumTerrains; ++i) {
    EXPECT_LE(p.knee_interval[static_cast<std::size_t>(i - 1)][0], p.knee_interval[static_cast<std::size_t>(i)][0]);
    EXPECT_LE(p.knee_interval[static_cast<std::size_t>(i - 1)][1], p.knee_interval[static_cast<std::size_t>(i)][1]);
  }
  EXPECT_LT(p.knee_interval[0][0], p.knee_interval[3][0]);
  p.knee_interval[2] = {S(0.2), S(0.8)};
  EXPECT_EQ(unirelo::knee_error<S>({S(0.5), S(0.2)}, Terrain::kSlope10, p), S(0));
  EXPECT_NEAR(unirelo::knee_error<S>({S(0.1), S(0.5)}, Terrain::kSlope10, p), S(0.01), tol<S>());
  EXPECT_NEAR(unirelo::knee_error<S>({S(0.1), S(1.1)}, Terrain::kSlope10, p), S(0.01 + 0.09), tol<S>());
  EXPECT_NEAR(unirelo::knee_error<S>({S(-0.8), S(2.8)}, Terrain::kSlope10, p), S(1.0 + 4.0), tol<S>() * 10);
  // A knee posture fine on flat ground violates the slope-15 interval.
  EXPECT_EQ(unirelo::knee_error<S>({S(0.3), S(0.3)}, Terrain::kFlat, FeasibilityParams<S>{}), S(0));
  EXPECT_GT(unirelo::knee_error<S>({S(0.3), S(0.3)}, Terrain::kSlope15, FeasibilityParams<S>{}), S(0));
  EXPECT_TRUE(std::isnan(unirelo::knee_error<S>({std::numeric_limits<S>::quiet_NaN(), S(0.3)}, Terrain::kFlat, p)));
}

TYPED_TEST(FeasibilityTest, SlipByHand) {
  using S = TypeParam;
  FeasibilityParams<S> p;
  const double th = 0.25;
  const TangentFrame<S> f = unirelo::make_tangent_frame<S>(slope_normal<S>(th));
  StepSignals<S> s = zeroed<S>();
  s.num_sites = 2;
  const Vec3<S> tan_x(static_cast<S>(std::cos(th)), 0, static_cast<S>(std::sin(th)));
  s.v_WF[0] = tan_x * S(0.3) + f.n * S(5);  // the normal component must not count
  s.v_WF[1] = Vec3<S>(0, S(0.4), 0);
  // No load: 0.
  EXPECT_EQ(unirelo::slip_error(s, f, p), S(0));
  // Left loaded only: 0.09 / (1 + ε).
  s.f_WS[0] = f.n * S(100);
  EXPECT_NEAR(unirelo::slip_error(s, f, p), S(0.09 / (1 + 1e-6)), tol<S>());
  // Both loaded: (0.09 + 0.16) / (2 + ε).
  s.f_WS[1] = f.n * S(100);
  EXPECT_NEAR(unirelo::slip_error(s, f, p), S(0.25 / (2 + 1e-6)), tol<S>());
  // Right foot's site missing (num_sites = 1): back to the left foot only.
  s.num_sites = 1;
  EXPECT_NEAR(unirelo::slip_error(s, f, p), S(0.09 / (1 + 1e-6)), tol<S>());
  s.num_sites = 0;
  EXPECT_EQ(unirelo::slip_error(s, f, p), S(0));
}

TYPED_TEST(FeasibilityTest, DownhillDrift) {
  using S = TypeParam;
  const Vec3<S> g(0, 0, S(-9.81));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  // Flat ground: exactly zero whatever the velocity.
  const TangentFrame<S> flat = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  for (int i = 0; i < 200; ++i)
    EXPECT_EQ(unirelo::downhill_drift(flat, g, Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>().eval()), S(0));
  // Zero gravity: zero.
  const TangentFrame<S> sl = unirelo::make_tangent_frame<S>(slope_normal<S>(15 * M_PI / 180));
  EXPECT_EQ(unirelo::downhill_drift(sl, Vec3<S>::Zero().eval(), Vec3<S>(-1, 0, 0)), S(0));
  const double th = 15 * M_PI / 180;
  const Vec3<S> down_dir(static_cast<S>(-std::cos(th)), 0, static_cast<S>(-std::sin(th)));
  // Going downhill at 0.7 m/s along the slope: drift 0.7; plus a normal and a lateral component that
  // must not count.
  EXPECT_NEAR(unirelo::downhill_drift(sl, g, Vec3<S>(down_dir * S(0.7) + sl.n * S(3) + Vec3<S>(0, 2, 0))), S(0.7),
              tol<S>() * 10);
  // Uphill or sideways: 0.
  EXPECT_EQ(unirelo::downhill_drift(sl, g, Vec3<S>(-down_dir * S(0.7))), S(0));
  EXPECT_NEAR(unirelo::downhill_drift(sl, g, Vec3<S>(0, 1, 0)), S(0), tol<S>());
  // Random velocities: equals [d·v]_+ with d computed by hand; scale of g is irrelevant.
  for (int i = 0; i < 200; ++i) {
    const Vec3<S> v = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
    const S expect = std::max(S(0), down_dir.dot(v));
    EXPECT_NEAR(unirelo::downhill_drift(sl, g, v), expect, tol<S>() * 10);
    EXPECT_NEAR(unirelo::downhill_drift(sl, Vec3<S>(g * S(0.01)), v), expect, tol<S>() * 10);
  }
}

TYPED_TEST(FeasibilityTest, FeasibilityRewardByHand) {
  using S = TypeParam;
  FeasibilityParams<S> p;
  p.w_c = S(0.5);
  p.w_m = S(5);
  p.w_k = S(2);
  p.w_s = S(3);
  p.w_d = S(4);
  const double th = 15 * M_PI / 180;
  for (const Terrain xi : {Terrain::kSlope15, Terrain::kFlat}) {
    StepSignals<S> s = zeroed<S>();
    s.terrain = xi;
    s.n_W = xi == Terrain::kFlat ? Vec3<S>::UnitZ() : slope_normal<S>(th);
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(s.n_W);
    s.h = S(0.55);
    s.o = S(0.8);
    s.knee = {S(0.2), S(1.2)};
    s.num_sites = 4;
    s.f_WS[0] = f.n * S(150);
    s.f_WS[1] = f.n * S(10);   // unloaded
    s.f_WS[2] = f.n * S(40);   // a loaded hand
    s.f_WS[3] = f.n * S(-40);  // not loaded
    s.v_WF[0] = f.t1 * S(0.2);
    s.v_WF[1] = f.t2 * S(9);  // unloaded: ignored
    s.v_WR = xi == Terrain::kFlat ? Vec3<S>(-1, 0, 0) : Vec3<S>(static_cast<S>(-std::cos(th) * 0.5), 0, static_cast<S>(-std::sin(th) * 0.5));
    const S margin = S(0.03);
    const auto r = unirelo::feasibility(s, margin, p);
    // By hand.
    const double zeta = 1 / (1 + std::exp(-(20 * (0.55 - 0.5) + 8 * (0.8 - 0.7))));
    const auto& iv = p.knee_interval[static_cast<std::size_t>(xi)];
    auto d2 = [&](double q) {
      const double lo = static_cast<double>(iv[0]), hi = static_cast<double>(iv[1]);
      const double d = q < lo ? lo - q : (q > hi ? q - hi : 0);
      return d * d;
    };
    const double knee = d2(0.2) + d2(1.2);
    const double slip = 0.04 / (1 + 1e-6);
    const double down = xi == Terrain::kFlat ? 0.0 : 0.5;
    const double chi = xi == Terrain::kFlat ? 0.0 : 1.0;
    const double feas = (1 - zeta) * 0.5 * std::log(1 + 2) + zeta * (5 * 0.03 - 2 * knee - 3 * slip - chi * 4 * down);
    EXPECT_EQ(r.n_c, 2);
    EXPECT_NEAR(r.zeta, S(zeta), tol<S>());
    EXPECT_NEAR(r.knee_err, S(knee), tol<S>());
    EXPECT_NEAR(r.slip, S(slip), tol<S>());
    EXPECT_NEAR(r.down, S(down), tol<S>() * 10);
    EXPECT_NEAR(r.feas, S(feas), tol<S>() * 10);
    // The frame-taking overload gives the same.
    EXPECT_EQ(unirelo::feasibility(s, f, margin, p).feas, r.feas);
  }
}

TYPED_TEST(FeasibilityTest, ScalarFeasibilityRewardByHand) {
  using S = TypeParam;
  FeasibilityParams<S> p;
  p.w_c = S(0.5);
  p.w_m = S(5);
  p.w_k = S(2);
  p.w_s = S(3);
  p.w_d = S(4);
  unirelo::FeasibilityRewardInputs<S> in;
  in.zeta = S(0.25);
  in.n_c = 3;
  in.margin = S(0.04);
  in.knee_err = S(0.1);
  in.slip = S(0.05);
  in.down = S(0.5);
  // 0.75·0.5·log 4 + 0.25·(5·0.04 − 2·0.1 − 3·0.05 − 4·0.5) = 0.375 log 4 + 0.25·(−2.15).
  const double slope = 0.375 * std::log(4.0) - 0.5375;
  const double flat = 0.375 * std::log(4.0) + 0.25 * (0.2 - 0.2 - 0.15);
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kSlope10, p), S(slope), tol<S>() * 10);
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kSlope15, p), S(slope), tol<S>() * 10);
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kFlat, p), S(flat), tol<S>() * 10);
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kGravel, p), S(flat), tol<S>() * 10);
  // χ_ξ = 0 ignores e^down entirely, even a NaN or infinite one; on a slope it propagates.
  in.down = std::numeric_limits<S>::infinity();
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kFlat, p), S(flat), tol<S>() * 10);
  in.down = std::numeric_limits<S>::quiet_NaN();
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kGravel, p), S(flat), tol<S>() * 10);
  EXPECT_TRUE(std::isnan(unirelo::feasibility_reward(in, Terrain::kSlope10, p)));
  // Limits: ζ = 0 is w_c log(1 + n^c) whatever the rest; negative n^c reads as 0.
  in.down = S(0.5);
  in.zeta = S(0);
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kSlope10, p), S(0.5 * std::log(4.0)), tol<S>());
  in.n_c = -5;
  EXPECT_EQ(unirelo::feasibility_reward(in, Terrain::kSlope10, p), S(0));
  // ζ = 1 is the stability part alone.
  in.zeta = S(1);
  EXPECT_NEAR(unirelo::feasibility_reward(in, Terrain::kFlat, p), S(0.2 - 0.2 - 0.15), tol<S>());
  // NaN margin propagates.
  in.margin = std::numeric_limits<S>::quiet_NaN();
  EXPECT_TRUE(std::isnan(unirelo::feasibility_reward(in, Terrain::kFlat, p)));
}

TYPED_TEST(FeasibilityTest, ScalarFeasibilityRewardIsWhatTheSignalsPathReturns) {
  using S = TypeParam;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  FeasibilityParams<S> p;
  for (int trial = 0; trial < 500; ++trial) {
    StepSignals<S> s = zeroed<S>();
    s.terrain = static_cast<Terrain>(trial % unirelo::kNumTerrains);
    s.n_W = Vec3<S>(S(0.2 * u(rng)), S(0.2 * u(rng)), S(1));
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(s.n_W);
    s.h = S(0.5 + 0.4 * u(rng));
    s.o = S(0.6 + 0.4 * u(rng));
    s.knee = {S(0.5 + u(rng)), S(0.5 + u(rng))};
    s.num_sites = 6;
    for (int j = 0; j < 6; ++j) s.f_WS[static_cast<std::size_t>(j)] = f.n * S(40 + 40 * u(rng));
    s.v_WF[0] = Vec3<S>(S(u(rng)), S(u(rng)), S(u(rng)));
    s.v_WF[1] = Vec3<S>(S(u(rng)), S(u(rng)), S(u(rng)));
    s.v_WR = Vec3<S>(S(u(rng)), S(u(rng)), S(u(rng)));
    const S margin = S(0.1 * u(rng));
    const auto r = unirelo::feasibility(s, f, margin, p);
    unirelo::FeasibilityRewardInputs<S> in;
    in.zeta = r.zeta;
    in.n_c = r.n_c;
    in.margin = margin;
    in.knee_err = r.knee_err;
    in.slip = r.slip;
    in.down = r.down;
    ASSERT_EQ(unirelo::feasibility_reward(in, s.terrain, p), r.feas) << trial;  // bit for bit
    // and, independently, the paper's formula in double.
    const double chi = unirelo::is_inclined(s.terrain) ? 1 : 0;
    const double z = r.zeta;
    const double ref = (1 - z) * static_cast<double>(p.w_c) * std::log(1.0 + r.n_c) +
                       z * (static_cast<double>(p.w_m) * margin - static_cast<double>(p.w_k) * r.knee_err -
                            static_cast<double>(p.w_s) * r.slip - chi * static_cast<double>(p.w_d) * r.down);
    ASSERT_NEAR(static_cast<double>(r.feas), ref, 1e-5 * (1 + std::abs(ref))) << trial;
  }
}

TYPED_TEST(FeasibilityTest, EarlyAndLateRecoveryLimits) {
  using S = TypeParam;
  FeasibilityParams<S> p;
  StepSignals<S> s = zeroed<S>();
  s.num_sites = 6;
  for (int j = 0; j < 6; ++j) s.f_WS[static_cast<std::size_t>(j)] = Vec3<S>(0, 0, 50);
  // Lying: ζ ≈ 0, R_feas ≈ w_c log(1 + 6) whatever the margin.
  s.h = S(-10);
  s.o = S(-1);
  EXPECT_NEAR(unirelo::feasibility(s, S(-1), p).feas, p.w_c * std::log(S(7)), tol<S>());
  // Standing: ζ = 1, R_feas = w_m m − ... (knees in range, no slip, flat).
  s.h = S(10);
  s.o = S(1);
  EXPECT_NEAR(unirelo::feasibility(s, S(0.05), p).feas, p.w_m * S(0.05), tol<S>());
}

TYPED_TEST(FeasibilityTest, ValidateRejectsBadParams) {
  using S = TypeParam;
  FeasibilityParams<S> p;
  EXPECT_NO_THROW(unirelo::validate(p));
  EXPECT_NO_THROW(p.validate());
  p.w_m = S(-1);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.epsilon = S(0);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  p = {};
  p.knee_interval[3] = {S(1), S(0.5)};
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  p = {};
  p.k_h = std::numeric_limits<S>::quiet_NaN();
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
}

}  // namespace
