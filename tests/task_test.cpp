// Tests for unirelo/task.hpp: rise terms, heading frame (orthonormality, definition, fallbacks),
// heading velocities, command-tracking kernels and the α blend of Eq. (11).
#include "unirelo/task.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>  // test-only: rotations to build R_WB, cross products for checks

#include <cmath>
#include <limits>
#include <random>

#include "unirelo/random.hpp"

namespace unirelo {
namespace {

template <typename Scalar>
class TaskTest : public ::testing::Test {
 protected:
  static Scalar tol() { return Scalar(64) * std::numeric_limits<Scalar>::epsilon(); }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(TaskTest, Scalars);

TYPED_TEST(TaskTest, RiseTermsByHand) {
  using S = TypeParam;
  TaskParams<S> p;
  p.validate();
  const S t = this->tol();
  EXPECT_NEAR(rise_height_term(S(0.39), p), S(0.5), t);  // 0.39 / 0.78
  EXPECT_EQ(rise_height_term(S(0.78), p), S(1));
  EXPECT_EQ(rise_height_term(S(1.5), p), S(1));
  EXPECT_EQ(rise_height_term(S(-0.2), p), S(0));
  EXPECT_EQ(rise_height_term(std::numeric_limits<S>::quiet_NaN(), p), S(0));
  EXPECT_EQ(rise_upright_term(S(1)), S(1));
  EXPECT_EQ(rise_upright_term(S(-1)), S(0));
  EXPECT_NEAR(rise_upright_term(S(0)), S(0.5), t);
  EXPECT_NEAR(rise_upright_term(S(0.6)), S(0.8), t);
  EXPECT_EQ(rise_upright_term(S(3)), S(1));
  EXPECT_EQ(rise_upright_term(std::numeric_limits<S>::quiet_NaN()), S(0));
  // 4.5 · 0.5 + 1.0 · 0.8 = 3.05
  const RiseTerms<S> r = rise_terms(S(0.39), S(0.6), p);
  EXPECT_NEAR(r.total, S(3.05), S(4) * t);
  EXPECT_EQ(rise_reward(S(0.39), S(0.6), p), r.total);
  // Range over a grid; monotone in h and o.
  S prev = S(-1);
  for (int k = -50; k <= 150; ++k) {
    const S h = static_cast<S>(k) / S(100);
    const S v = rise_reward(h, S(0.3), p);
    EXPECT_GE(v, prev);
    EXPECT_LE(v, p.w_height + p.w_upright);
    EXPECT_GE(v, S(0));
    prev = v;
  }
}

TYPED_TEST(TaskTest, RiseProductFormByHandAndBelowTheSum) {
  using S = TypeParam;
  TaskParams<S> sum, prod;
  prod.rise_form = RiseForm::kProduct;
  const S t = this->tol();
  // (4.5 + 1.0) · 0.5 · 0.8 = 2.2 (the sum form gives 3.05 here)
  EXPECT_NEAR(rise_reward(S(0.39), S(0.6), prod), S(2.2), S(4) * t);
  const RiseTerms<S> r = rise_terms(S(0.39), S(0.6), prod);
  EXPECT_NEAR(r.r_height, S(0.5), t);  // the logged pieces are the same in both forms
  EXPECT_NEAR(r.r_upright, S(0.8), t);
  // Upright standing pays the full 5.5 in both forms; upside down pays nothing in the product.
  EXPECT_NEAR(rise_reward(S(0.78), S(1), prod), S(5.5), S(4) * t);
  EXPECT_EQ(rise_reward(S(0.78), S(-1), prod), S(0));
  // The pose the sum form rewards from prone: pelvis at 0.45 m, o = -0.5 (hips up, head down):
  // sum 4.5 · 0.45/0.78 + 1 · 0.25 = 2.846; product 5.5 · 0.45/0.78 · 0.25 = 0.793. Kneeling
  // upright (0.42 m, o = 0.9): sum 2.423 + 0.95 = 3.373; product 5.5 · 0.42/0.78 · 0.95 = 2.813.
  EXPECT_NEAR(rise_reward(S(0.45), S(-0.5), sum), S(4.5 * 0.45 / 0.78 + 0.25), S(8) * t);
  EXPECT_NEAR(rise_reward(S(0.45), S(-0.5), prod), S(5.5 * 0.45 / 0.78 * 0.25), S(8) * t);
  EXPECT_NEAR(rise_reward(S(0.42), S(0.9), prod), S(5.5 * 0.42 / 0.78 * 0.95), S(8) * t);
  const S pike_gap_sum = rise_reward(S(0.42), S(0.9), sum) - rise_reward(S(0.45), S(-0.5), sum);
  const S pike_gap_prod = rise_reward(S(0.42), S(0.9), prod) - rise_reward(S(0.45), S(-0.5), prod);
  EXPECT_GT(pike_gap_prod, S(3) * pike_gap_sum);
  // Properties on a grid: within [0, w_h + w_o], never above the sum, monotone in h and in o, and
  // equal to the sum exactly where both terms are 0 or 1.
  for (int i = -10; i <= 100; ++i) {
    S prev_o = S(-1);
    for (int j = -110; j <= 110; j += 5) {
      const S h = static_cast<S>(i) / S(100), o = static_cast<S>(j) / S(100);
      const S vp = rise_reward(h, o, prod), vs = rise_reward(h, o, sum);
      EXPECT_GE(vp, S(0));
      EXPECT_LE(vp, prod.w_height + prod.w_upright + t);
      EXPECT_LE(vp, vs + S(8) * t);
      EXPECT_GE(vp, prev_o - t);
      prev_o = vp;
      if (i > 0) {
        EXPECT_GE(vp + t, rise_reward(static_cast<S>(i - 1) / S(100), o, prod));
      }
    }
  }
  EXPECT_EQ(rise_reward(std::numeric_limits<S>::quiet_NaN(), S(1), prod), S(0));
}

template <typename S>
Mat3<S> rot(S yaw, S pitch, S roll) {
  return (Eigen::AngleAxis<S>(yaw, Vec3<S>::UnitZ()) * Eigen::AngleAxis<S>(pitch, Vec3<S>::UnitY()) *
          Eigen::AngleAxis<S>(roll, Vec3<S>::UnitX()))
      .toRotationMatrix();
}

template <typename S>
void expect_orthonormal_right_handed(const HeadingFrame<S>& f, S tol) {
  EXPECT_NEAR(f.x_H.norm(), S(1), tol);
  EXPECT_NEAR(f.y_H.norm(), S(1), tol);
  EXPECT_NEAR(f.z_H.norm(), S(1), tol);
  EXPECT_NEAR(f.x_H.dot(f.z_H), S(0), tol);
  EXPECT_NEAR(f.x_H.dot(f.y_H), S(0), tol);
  EXPECT_NEAR((f.z_H.cross(f.x_H) - f.y_H).norm(), S(0), tol);
}

TYPED_TEST(TaskTest, HeadingFrameDefinition) {
  using S = TypeParam;
  std::mt19937 rng(17u);
  std::uniform_real_distribution<double> u(-3.0, 3.0), tilt(-0.3, 0.3);
  for (int k = 0; k < 500; ++k) {
    const Vec3<S> n = (rot(static_cast<S>(u(rng)), static_cast<S>(tilt(rng)), static_cast<S>(tilt(rng))) * Vec3<S>::UnitZ()).eval();
    const Mat3<S> R = rot(static_cast<S>(u(rng)), static_cast<S>(u(rng)), static_cast<S>(u(rng)));
    const HeadingFrame<S> f = heading_frame(n, R);
    expect_orthonormal_right_handed(f, S(16) * this->tol());
    EXPECT_NEAR((f.z_H - n).norm(), S(0), this->tol());
    // x_H is along the tangent projection of x_B with a positive component.
    const Vec3<S> xb = R.col(0);
    const Vec3<S> proj = xb - n * n.dot(xb);
    if (proj.norm() > S(1e-2)) {
      EXPECT_EQ(f.fallback, 0);
      EXPECT_NEAR((f.x_H - proj.normalized()).norm(), S(0), S(1e3) * this->tol());
    }
  }
  // Flat ground, yaw ψ: x_H = (cos ψ, sin ψ, 0) regardless of pitch (|pitch| < 90°).
  const S psi = S(0.7);
  const HeadingFrame<S> f = heading_frame(Vec3<S>::UnitZ().eval(), rot(psi, S(0.5), S(-0.4)));
  EXPECT_NEAR(f.x_H[0], std::cos(psi), S(16) * this->tol());
  EXPECT_NEAR(f.x_H[1], std::sin(psi), S(16) * this->tol());
  EXPECT_NEAR(f.x_H[2], S(0), S(16) * this->tol());
  // A non-unit normal is normalized.
  const HeadingFrame<S> f2 = heading_frame(Vec3<S>(S(0), S(0), S(5)), Mat3<S>::Identity().eval());
  EXPECT_EQ(f2.z_H, Vec3<S>::UnitZ());
  EXPECT_EQ(f2.x_H, Vec3<S>::UnitX());
}

TYPED_TEST(TaskTest, HeadingFrameFallbacks) {
  using S = TypeParam;
  // Base x along the normal (robot pitched 90° nose-down on flat ground) → world x.
  const Mat3<S> nose_down = rot(S(0.3), S(std::acos(-1.0) / 2), S(0));
  ASSERT_NEAR(std::abs(nose_down.col(0)[2]), S(1), S(1e-6));
  Mat3<S> exact = Mat3<S>::Identity();
  exact.col(0) = Vec3<S>::UnitZ();
  exact.col(2) = -Vec3<S>::UnitX();
  HeadingFrame<S> f = heading_frame(Vec3<S>::UnitZ().eval(), exact);
  EXPECT_EQ(f.fallback, 1);
  EXPECT_EQ(f.x_H, Vec3<S>::UnitX());
  EXPECT_EQ(f.y_H, Vec3<S>::UnitY());
  // Normal along world x and base x along it → world x degenerate too → world y.
  Mat3<S> r2 = Mat3<S>::Identity();
  f = heading_frame(Vec3<S>::UnitX().eval(), r2);
  EXPECT_EQ(f.fallback, 2);
  EXPECT_EQ(f.x_H, Vec3<S>::UnitY());
  expect_orthonormal_right_handed(f, this->tol());
  // Degenerate normal (zero / NaN) → world z, +4.
  f = heading_frame(Vec3<S>::Zero().eval(), Mat3<S>::Identity().eval());
  EXPECT_EQ(f.fallback, 4);
  EXPECT_EQ(f.z_H, Vec3<S>::UnitZ());
  EXPECT_EQ(f.x_H, Vec3<S>::UnitX());
  f = heading_frame(Vec3<S>::Constant(std::numeric_limits<S>::quiet_NaN()).eval(), exact);
  EXPECT_EQ(f.fallback, 5);
  expect_orthonormal_right_handed(f, this->tol());
  // Non-finite R_WB → world x.
  Mat3<S> bad = Mat3<S>::Identity();
  bad(0, 0) = std::numeric_limits<S>::infinity();
  f = heading_frame(Vec3<S>::UnitZ().eval(), bad);
  EXPECT_EQ(f.fallback, 1);
  expect_orthonormal_right_handed(f, this->tol());
}

TYPED_TEST(TaskTest, HeadingVelocitiesOnASlope) {
  using S = TypeParam;
  // 15° slope rising along world +x: n = (-sin θ, 0, cos θ); robot faces uphill, yaw 0.
  const S th = static_cast<S>(15.0 * std::acos(-1.0) / 180.0);
  const Vec3<S> n(-std::sin(th), S(0), std::cos(th));
  const Mat3<S> R = rot(S(0), -th, S(0));  // base z along n, base x along the slope
  const HeadingFrame<S> f = heading_frame(n, R);
  const Vec3<S> uphill(std::cos(th), S(0), std::sin(th));
  EXPECT_NEAR((f.x_H - uphill).norm(), S(0), S(16) * this->tol());
  EXPECT_NEAR((f.y_H - Vec3<S>::UnitY()).norm(), S(0), S(16) * this->tol());
  // Walking 0.5 m/s uphill along the surface, 0.2 m/s left, turning at 0.3 rad/s about n.
  const Vec3<S> v = S(0.5) * uphill + S(0.2) * Vec3<S>::UnitY();
  const Vec3<S> w = S(0.3) * n;
  const Vec3<S> vel = heading_velocities(f, v, w);
  EXPECT_NEAR(vel[0], S(0.5), S(16) * this->tol());
  EXPECT_NEAR(vel[1], S(0.2), S(16) * this->tol());
  EXPECT_NEAR(vel[2], S(0.3), S(16) * this->tol());
  // Perfect tracking gives the full weights; the kernels by hand for an offset.
  const TaskParams<S> p;
  const CommandTerms<S> ct = command_terms(v, w, n, R, Vec3<S>(S(0.5), S(0.2), S(0.3)), p);
  EXPECT_NEAR(ct.r_lin, S(1), S(16) * this->tol());
  EXPECT_NEAR(ct.r_yaw, S(1), S(16) * this->tol());
  EXPECT_NEAR(ct.total, p.w_lin + p.w_yaw, S(16) * this->tol());
  const Vec3<S> cmd(S(0.8), S(-0.2), S(0.0));
  const CommandTerms<S> c2 = command_terms(v, w, n, R, cmd, p);
  const double elin = 0.3 * 0.3 + 0.4 * 0.4, eyaw = 0.09;
  EXPECT_NEAR(static_cast<double>(c2.r_lin), std::exp(-elin / 0.25), 1e-5);
  EXPECT_NEAR(static_cast<double>(c2.r_yaw), std::exp(-eyaw / 0.25), 1e-5);
  EXPECT_NEAR(static_cast<double>(command_reward(v, w, n, R, cmd, p)),
              0.65 * std::exp(-elin / 0.25) + 1.0 * std::exp(-eyaw / 0.25), 1e-5);
  EXPECT_NEAR((c2.velocity - vel).norm(), S(0), S(16) * this->tol());
  // Non-finite velocity → kernels 0, never NaN.
  const Vec3<S> vn = Vec3<S>::Constant(std::numeric_limits<S>::quiet_NaN());
  const CommandTerms<S> c3 = command_terms(vn, vn, n, R, cmd, p);
  EXPECT_EQ(c3.r_lin, S(0));
  EXPECT_EQ(c3.r_yaw, S(0));
  EXPECT_EQ(c3.total, S(0));
}

TYPED_TEST(TaskTest, TaskBlend) {
  using S = TypeParam;
  EXPECT_EQ(task_reward(S(0), S(3), S(1)), S(3));
  EXPECT_EQ(task_reward(S(1), S(3), S(1)), S(1));
  EXPECT_NEAR(task_reward(S(0.25), S(4), S(2)), S(3.5), this->tol());
  EXPECT_EQ(task_reward(S(-2), S(3), S(1)), S(3));
  EXPECT_EQ(task_reward(S(7), S(3), S(1)), S(1));
  EXPECT_EQ(task_reward(std::numeric_limits<S>::quiet_NaN(), S(3), S(1)), S(3));
  TaskParams<S> p;
  p.sigma_lin = S(0);
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TYPED_TEST(TaskTest, RetainRiseBlendByHandAndMonotone) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  // By hand: R_rise + α R_cmd, α clipped, NaN α → 0; kPaper is the 3-argument Eq. (11).
  EXPECT_EQ(task_reward(S(0), S(3), S(1), TaskBlend::kRetainRise), S(3));
  EXPECT_EQ(task_reward(S(1), S(3), S(1), TaskBlend::kRetainRise), S(4));
  EXPECT_NEAR(task_reward(S(0.25), S(4), S(2), TaskBlend::kRetainRise), S(4.5), this->tol());
  EXPECT_EQ(task_reward(S(-2), S(3), S(1), TaskBlend::kRetainRise), S(3));
  EXPECT_EQ(task_reward(S(7), S(3), S(1), TaskBlend::kRetainRise), S(4));
  EXPECT_EQ(task_reward(nan, S(3), S(1), TaskBlend::kRetainRise), S(3));
  EXPECT_EQ(task_reward(S(0.25), S(4), S(2), TaskBlend::kPaper), task_reward(S(0.25), S(4), S(2)));
  // The reason for the option: a standing robot (R_rise = 5.5, Table I maximum) tracking perfectly
  // (R_cmd = 1.65) earns less under Eq. (11) once viable than just before.
  const S rise = S(5.5), cmd = S(1.65);
  EXPECT_LT(task_reward(S(1), rise, cmd, TaskBlend::kPaper), task_reward(S(0.5), rise, cmd, TaskBlend::kPaper));
  // Property: kRetainRise is non-decreasing in α for any non-negative R_rise, R_cmd.
  std::uint64_t x = kSplitMix64Gamma;  // any non-zero xorshift seed
  auto u01 = [&x] {
    x ^= x << 13; x ^= x >> 7; x ^= x << 17;
    return S(static_cast<double>(x >> 11) * 0x1.0p-53);
  };
  for (int k = 0; k < 2000; ++k) {
    const S r = S(6) * u01(), c = S(2) * u01(), a = u01(), b = a + (S(1) - a) * u01();
    EXPECT_LE(task_reward(a, r, c, TaskBlend::kRetainRise), task_reward(b, r, c, TaskBlend::kRetainRise) + this->tol());
  }
}

}  // namespace
}  // namespace unirelo
