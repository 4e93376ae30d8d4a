// Tests for unirelo/amp.hpp: branch reward (Eq. 3) range and gradient, style fusion (Eq. 4), the
// gated LSQ discriminator objective (Eq. 5) and gradient penalty vs brute force and finite
// differences, and AmpHistory windows vs a naive std::vector history.
#include "unirelo/amp.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <deque>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>


#include "common/counting_new.hpp"

namespace unirelo {
namespace {

template <typename Scalar>
class AmpTest : public ::testing::Test {
 protected:
  static Scalar tol() { return Scalar(64) * std::numeric_limits<Scalar>::epsilon(); }
  static double fd_tol() { return std::is_same<Scalar, float>::value ? 2e-3 : 1e-6; }
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(AmpTest, Scalars);

TYPED_TEST(AmpTest, BranchRewardHandValuesAndRange) {
  using S = TypeParam;
  EXPECT_EQ(branch_reward(S(1)), S(1));
  EXPECT_EQ(branch_reward(S(-1)), S(0));
  EXPECT_EQ(branch_reward(S(3)), S(0));
  EXPECT_NEAR(branch_reward(S(0)), S(0.75), this->tol());   // 1 - 1/4
  EXPECT_NEAR(branch_reward(S(2)), S(0.75), this->tol());
  EXPECT_NEAR(branch_reward(S(-0.5)), S(1) - S(2.25) / S(4), this->tol());
  EXPECT_EQ(branch_reward(S(-5)), S(0));
  EXPECT_EQ(branch_reward(std::numeric_limits<S>::quiet_NaN()), S(0));
  EXPECT_EQ(branch_reward(std::numeric_limits<S>::infinity()), S(0));
  EXPECT_EQ(branch_reward(-std::numeric_limits<S>::infinity()), S(0));
  EXPECT_EQ(branch_reward(std::numeric_limits<S>::max()), S(0));
  for (int k = -4000; k <= 6000; ++k) {
    const S phi = static_cast<S>(k) / S(1000);
    const S r = branch_reward(phi);
    EXPECT_GE(r, S(0));
    EXPECT_LE(r, S(1));
    const double ref = std::max(0.0, 1.0 - 0.25 * (static_cast<double>(phi) - 1.0) * (static_cast<double>(phi) - 1.0));
    EXPECT_NEAR(static_cast<double>(r), ref, static_cast<double>(this->tol()));
  }
}

TYPED_TEST(AmpTest, BranchRewardGradientByFiniteDifferences) {
  using S = TypeParam;
  const double h = 1e-6;
  for (int k = -390; k <= 590; ++k) {
    const double phi = k / 100.0 + 0.003;  // stay off the kinks at -1 and 3
    const double fd = (branch_reward(phi + h) - branch_reward(phi - h)) / (2 * h);
    EXPECT_NEAR(static_cast<double>(branch_reward_grad(static_cast<S>(phi))), fd, this->fd_tol()) << phi;
  }
  EXPECT_EQ(branch_reward_grad(std::numeric_limits<S>::quiet_NaN()), S(0));
  EXPECT_EQ(branch_reward_grad(S(-1)), S(0));
  EXPECT_EQ(branch_reward_grad(S(3)), S(0));
}

TYPED_TEST(AmpTest, StyleRewardIsGatedSum) {
  using S = TypeParam;
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> ua(-0.2, 1.2), up(-2.0, 4.0);
  for (int k = 0; k < 500; ++k) {
    const S a = static_cast<S>(ua(rng));
    const Vec3<S> phi(static_cast<S>(up(rng)), static_cast<S>(up(rng)), static_cast<S>(up(rng)));
    const Vec3<S> g = gates(a);
    double ref = 0;
    for (int i = 0; i < 3; ++i) {
      const double d = static_cast<double>(phi[i]) - 1.0;
      ref += static_cast<double>(g[i]) * std::max(0.0, 1.0 - d * d / 4.0);
    }
    const S m = style_reward(g, phi);
    EXPECT_NEAR(static_cast<double>(m), ref, static_cast<double>(this->tol()));
    EXPECT_GE(m, S(0));
    EXPECT_LE(m, S(1) + this->tol());
    EXPECT_EQ(branch_rewards(phi)[1], branch_reward(phi[1]));
  }
  // All discriminators say "reference" → 1 for every gate vector; single mode reads slot 0 only.
  EXPECT_NEAR(style_reward(gates(S(0.37)), Vec3<S>::Ones().eval()), S(1), this->tol());
  const Vec3<S> phi(S(1), S(-3), S(-3));
  EXPECT_EQ(style_reward(gate_weights(S(0.9), GateMode::kSingle), phi), S(1));
  EXPECT_EQ(style_reward(gate_weights(S(0.9), GateMode::kHard), phi), S(0));
}

// Brute-force objective in double: mean (φ_ref-1)² + (1/N) Σ w (φ_π+1)².
double lsq_brute(const std::vector<double>& ref, const std::vector<double>& pol, const std::vector<double>& w) {
  double a = 0, b = 0;
  for (double v : ref) a += (v - 1) * (v - 1);
  for (std::size_t k = 0; k < pol.size(); ++k) b += w[k] * (pol[k] + 1) * (pol[k] + 1);
  return (ref.empty() ? 0.0 : a / static_cast<double>(ref.size())) + (pol.empty() ? 0.0 : b / static_cast<double>(pol.size()));
}

TYPED_TEST(AmpTest, DiscriminatorObjectiveValueAndGradient) {
  using S = TypeParam;
  std::mt19937 rng(11u);
  std::uniform_real_distribution<double> u(-2.0, 2.0), ua(0.0, 1.0);
  for (const GateMode mode : {GateMode::kContinuous, GateMode::kHard, GateMode::kSingle}) {
    for (int branch = 0; branch < 3; ++branch) {
      const int n_ref = 17, n_pi = 23;
      std::vector<S> ref(n_ref), pol(n_pi), alpha(n_pi), w(n_pi), g_ref(n_ref), g_pi(n_pi);
      for (auto& v : ref) v = static_cast<S>(u(rng));
      for (auto& v : pol) v = static_cast<S>(u(rng));
      for (auto& v : alpha) v = static_cast<S>(ua(rng));
      gated_policy_weights(alpha.data(), n_pi, branch, mode, w.data());
      for (int k = 0; k < n_pi; ++k) EXPECT_EQ(w[k], gate_weights(alpha[k], mode)[branch]);
      const LsqLoss<S> loss = lsq_discriminator_loss(ref.data(), n_ref, pol.data(), w.data(), n_pi,
                                                     g_ref.data(), g_pi.data());
      std::vector<double> rd(ref.begin(), ref.end()), pd(pol.begin(), pol.end()), wd(w.begin(), w.end());
      const double brute = lsq_brute(rd, pd, wd);
      EXPECT_NEAR(static_cast<double>(loss.total), brute, 1e-5 * (1 + brute));
      EXPECT_NEAR(static_cast<double>(loss.reference + loss.policy), static_cast<double>(loss.total), 1e-6);
      EXPECT_NEAR(static_cast<double>(loss.reference), lsq_brute(rd, {}, {}), 1e-5);
      // Gradient by central differences of the brute-force objective (in double).
      const double h = 1e-6;
      for (int k = 0; k < n_ref; ++k) {
        auto rp = rd, rm = rd;
        rp[k] += h;
        rm[k] -= h;
        EXPECT_NEAR(static_cast<double>(g_ref[k]), (lsq_brute(rp, pd, wd) - lsq_brute(rm, pd, wd)) / (2 * h), this->fd_tol());
      }
      for (int k = 0; k < n_pi; ++k) {
        auto pp = pd, pm = pd;
        pp[k] += h;
        pm[k] -= h;
        EXPECT_NEAR(static_cast<double>(g_pi[k]), (lsq_brute(rd, pp, wd) - lsq_brute(rd, pm, wd)) / (2 * h), this->fd_tol());
      }
    }
  }
}

TYPED_TEST(AmpTest, LossesAcceptAPlainNullptrForOptionalBuffers) {
  // Scalar is deduced from φ only, so the optional weight / gradient arguments take `nullptr`
  // without a cast; the value is the one computed with a gradient buffer, bit for bit.
  using S = TypeParam;
  const S phi[3] = {S(0.5), S(-2), S(1)};
  const S w[3] = {S(1), S(0.5), S(0.25)};
  S g[3] = {S(7), S(7), S(7)};
  // (1/3)[1·1.5² + 0.5·(−1)² + 0.25·2²] = (2.25 + 0.5 + 1) / 3 = 1.25.
  const S with_grad = lsq_policy_loss(phi, w, 3, g);
  EXPECT_NEAR(with_grad, S(1.25), this->tol());
  EXPECT_EQ(lsq_policy_loss(phi, w, 3, nullptr), with_grad);
  EXPECT_NEAR(g[1], S(2) * S(0.5) * S(-1) / S(3), this->tol());  // the buffer version did write
  // Both optional: plain LSGAN, (2.25 + 1 + 4) / 3.
  EXPECT_NEAR(lsq_policy_loss(phi, nullptr, 3, nullptr), S(7.25) / S(3), this->tol());
  // (1/3)[0.25 + 9 + 0] for the reference term.
  EXPECT_NEAR(lsq_reference_loss(phi, 3, nullptr), S(9.25) / S(3), this->tol());
  const LsqLoss<S> l = lsq_discriminator_loss(phi, 3, phi, nullptr, 3, nullptr, nullptr);
  EXPECT_NEAR(l.total, S(9.25) / S(3) + S(7.25) / S(3), this->tol());
  const LsqLoss<S> lw = lsq_discriminator_loss(phi, 3, phi, w, 3, nullptr, nullptr);
  EXPECT_EQ(lw.policy, with_grad);
}

TYPED_TEST(AmpTest, PolicyMeanDividesByBatchSizeNotWeightSum) {
  using S = TypeParam;
  // Two samples, weights 1 and 0: (1/N) Σ w (φ+1)² = (1/2)(2²) = 2, not 4 (which Σw would give).
  const S phi[2] = {S(1), S(5)};
  const S w[2] = {S(1), S(0)};
  EXPECT_NEAR(lsq_policy_loss(phi, w, 2, static_cast<S*>(nullptr)), S(2), this->tol());
  // Gates partition each sample's weight, so the three branches' policy terms sum to the plain one.
  const S alpha[3] = {S(0.1), S(0.5), S(0.95)};
  const S pol[3] = {S(0.3), S(-0.7), S(1.9)};
  S sum = S(0);
  for (int b = 0; b < 3; ++b) {
    S wb[3];
    gated_policy_weights(alpha, 3, b, GateMode::kContinuous, wb);
    sum += lsq_policy_loss(pol, wb, 3, static_cast<S*>(nullptr));
  }
  EXPECT_NEAR(sum, lsq_policy_loss(pol, static_cast<const S*>(nullptr), 3, static_cast<S*>(nullptr)), this->tol());
  // Empty batches and bad branch.
  EXPECT_EQ(lsq_reference_loss(phi, 0, static_cast<S*>(nullptr)), S(0));
  EXPECT_EQ(lsq_policy_loss(phi, w, -3, static_cast<S*>(nullptr)), S(0));
  S wb[3] = {S(9), S(9), S(9)};
  gated_policy_weights(alpha, 3, 3, GateMode::kContinuous, wb);
  EXPECT_EQ(wb[0] + wb[1] + wb[2], S(0));
  // NaN propagates into the loss (documented).
  const S bad[1] = {std::numeric_limits<S>::quiet_NaN()};
  EXPECT_TRUE(std::isnan(lsq_reference_loss(bad, 1, static_cast<S*>(nullptr))));
}

TYPED_TEST(AmpTest, GradientPenaltyValueAndGradient) {
  using S = TypeParam;
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const int n = 6, d = 4;
  const double w_gp = 10.0;
  std::vector<S> g(n * d), dg(n * d);
  for (auto& v : g) v = static_cast<S>(u(rng));
  const S val = gradient_penalty(g.data(), n, d, static_cast<S>(w_gp), dg.data());
  auto brute = [&](const std::vector<double>& gg) {
    double s = 0;
    for (int k = 0; k < n; ++k) {
      double row = 0;
      for (int j = 0; j < d; ++j) row += gg[k * d + j] * gg[k * d + j];
      s += row;
    }
    return w_gp / 2 * s / n;
  };
  std::vector<double> gd(g.begin(), g.end());
  EXPECT_NEAR(static_cast<double>(val), brute(gd), 1e-5 * brute(gd));
  const double h = 1e-6;
  for (int i = 0; i < n * d; ++i) {
    auto p = gd, m = gd;
    p[i] += h;
    m[i] -= h;
    EXPECT_NEAR(static_cast<double>(dg[i]), (brute(p) - brute(m)) / (2 * h), this->fd_tol() * 10);
  }
  EXPECT_EQ(gradient_penalty(g.data(), 0, d, S(10), dg.data()), S(0));
  EXPECT_EQ(gradient_penalty(g.data(), n, 0, S(10), static_cast<S*>(nullptr)), S(0));
}

// Naive reference history: the full list of frames since the last reset, padded with the reset frame.
template <typename S>
struct NaiveHistory {
  std::vector<std::vector<S>> frames;  // oldest first
  int d;
  explicit NaiveHistory(int dim) : frames(), d(dim) { frames.assign(10, std::vector<S>(dim, S(0))); }
  void reset(const std::vector<S>& f) { frames.assign(10, f); }
  void push(const std::vector<S>& f) { frames.push_back(f); }
  S at(int h_total, int col, int row) const {  // window of length h_total, column col (0 oldest)
    return frames[frames.size() - static_cast<std::size_t>(h_total) + static_cast<std::size_t>(col)][row];
  }
};

TYPED_TEST(AmpTest, HistoryWindowsMatchNaiveHistory) {
  using S = TypeParam;
  const int n_env = 4, dim = 3;
  for (const int cap : {10, 13}) {
    AmpHistory<S> hist(n_env, dim, cap);
    std::vector<NaiveHistory<S>> naive(n_env, NaiveHistory<S>(dim));
    std::mt19937 rng(1234u + static_cast<unsigned>(cap));
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> pick(0, 9), envd(0, n_env - 1);
    std::vector<S> f(dim);
    Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> out;
    for (int step = 0; step < 3000; ++step) {
      const int e = envd(rng);
      for (auto& v : f) v = static_cast<S>(u(rng));
      if (pick(rng) == 0) {
        if (step % 2 == 0) {
          hist.reset(e, f.data());
        } else {
          hist.reset(e, Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(f.data(), dim));
        }
        naive[e].reset(f);
      } else {
        if (step % 3 == 0) {
          hist.push(e, Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(f.data(), dim));
        } else {
          hist.push(e, f.data());
        }
        naive[e].push(f);
      }
      for (int env = 0; env < n_env; ++env) {
        for (int hz = 1; hz <= cap; ++hz) {
          if (hz > 10 && hz != cap) continue;
          // Before enough pushes, the naive history is padded with 10 copies only; skip longer windows.
          if (static_cast<int>(naive[env].frames.size()) < hz) continue;
          const auto w = hist.window(env, hz);
          ASSERT_EQ(w.rows(), dim);
          ASSERT_EQ(w.cols(), hz);
          // No copy: the map points into the internal buffer.
          EXPECT_GE(w.data(), hist.buffer_begin());
          EXPECT_LE(w.data() + dim * hz, hist.buffer_end());
          for (int c = 0; c < hz; ++c) {
            for (int r = 0; r < dim; ++r) ASSERT_EQ(w(r, c), naive[env].at(hz, c, r)) << "step " << step;
          }
        }
      }
      if (step % 97 == 0) {
        for (const int hz : kBranchHorizon) {
          out.resize(dim * hz, n_env);
          hist.gather(hz, out);
          for (int env = 0; env < n_env; ++env) {
            const auto w = hist.window(env, hz);
            for (int c = 0; c < hz; ++c) {
              for (int r = 0; r < dim; ++r) ASSERT_EQ(out(c * dim + r, env), w(r, c));
            }
          }
        }
      }
    }
  }
}

TYPED_TEST(AmpTest, HistoryResetFillsWithFirstFrameAndPushAllWorks) {
  using S = TypeParam;
  AmpHistory<S> hist(2, 2);
  // Before any reset every slot is zero.
  EXPECT_EQ(hist.window(0, 10).cwiseAbs().maxCoeff(), S(0));
  const S z0[2] = {S(1), S(2)};
  hist.reset(1, z0);
  const auto w = hist.window(1, 10);
  for (int c = 0; c < 10; ++c) {
    EXPECT_EQ(w(0, c), S(1));
    EXPECT_EQ(w(1, c), S(2));
  }
  const S frames[4] = {S(3), S(4), S(5), S(6)};  // D × N: env 0 ← (3,4), env 1 ← (5,6)
  hist.push_all(frames);
  EXPECT_EQ(hist.window(0, 1)(0, 0), S(3));
  EXPECT_EQ(hist.window(1, 1)(1, 0), S(6));
  EXPECT_EQ(hist.window(1, 2)(0, 0), S(1));  // the frame before is the reset frame
  // Window crossing the reset never shows the previous episode.
  hist.push(1, frames);
  hist.reset(1, frames + 2);
  const auto w2 = hist.window(1, 5);
  for (int c = 0; c < 5; ++c) EXPECT_EQ(w2(0, c), S(5));
}

TYPED_TEST(AmpTest, HotPathsDoNotAllocate) {
  using S = TypeParam;
  const int n = 8, dim = 5;
  AmpHistory<S> hist(n, dim);
  std::vector<S> frame(dim, S(0.5)), frames(static_cast<std::size_t>(n * dim), S(0.25));
  std::vector<S> out(static_cast<std::size_t>(n * dim * 10));
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> out_m(dim * 5, n);
  const Eigen::Matrix<S, Eigen::Dynamic, 1> frame_v = Eigen::Matrix<S, Eigen::Dynamic, 1>::Constant(dim, S(2));
  std::vector<S> phi(16, S(0.1)), w(16, S(0.5)), g(16), alpha(16, S(0.3));
  S acc = S(0);
  const long before = unirelo_test::allocation_count();
  for (int step = 0; step < 50; ++step) {
    hist.reset(step % n, frame.data());
    hist.reset((step + 1) % n, frame_v);
    hist.push(step % n, frame.data());
    hist.push((step + 3) % n, frame_v);
    hist.push_all(frames.data());
    for (const int h : kBranchHorizon) acc += hist.window(step % n, h).sum();
    hist.gather(10, out.data(), dim * 10, n);
    hist.gather(5, out_m);
    acc += lsq_discriminator_loss(phi.data(), 16, phi.data(), w.data(), 16, g.data(), g.data()).total;
    acc += gradient_penalty(phi.data(), 4, 4, S(10), g.data());
    gated_policy_weights(alpha.data(), 16, 1, GateMode::kHard, w.data());
    acc += style_reward(gates(S(0.4)), Vec3<S>(S(1), S(0.5), S(0)));
  }
  EXPECT_EQ(unirelo_test::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(acc));
  // The counter does see allocations (so the check above can fail).
  AmpHistory<S>* volatile extra = new AmpHistory<S>(1, 1);
  EXPECT_GT(unirelo_test::allocation_count(), before);
  delete extra;
}

TYPED_TEST(AmpTest, HistoryThrowsOnBadSizes) {
  using S = TypeParam;
  EXPECT_THROW(AmpHistory<S>(0, 3), std::invalid_argument);
  EXPECT_THROW(AmpHistory<S>(2, 0), std::invalid_argument);
  EXPECT_THROW(AmpHistory<S>(2, 3, 9), std::invalid_argument);
  AmpHistory<S> hist(2, 3);
  std::vector<S> out(3 * 5 * 2);
  EXPECT_THROW(hist.gather(11, out.data(), 33, 2), std::invalid_argument);
  EXPECT_THROW(hist.gather(0, out.data(), 0, 2), std::invalid_argument);
  EXPECT_THROW(hist.gather(5, out.data(), 15, 3), std::invalid_argument);
  EXPECT_NO_THROW(hist.gather(5, out.data(), 15, 2));
  EXPECT_EQ(hist.num_envs(), 2);
  EXPECT_EQ(hist.frame_dim(), 3);
  EXPECT_EQ(hist.capacity(), 10);
}

}  // namespace
}  // namespace unirelo
