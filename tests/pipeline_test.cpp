// Tests for unirelo/pipeline.hpp: end-to-end reward on hand-made standing and lying states,
// the two-stage style application, the w/o-TCG ablation, batched == per-env (bitwise) and threads.
#include "unirelo/pipeline.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

namespace {

using unirelo::PipelineParams;
using unirelo::PotentialTracker;
using unirelo::RewardBreakdown;
using unirelo::StepSignals;
using unirelo::Terrain;
using unirelo::Vec3;

template <typename Scalar>
class PipelineTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PipelineTest, Scalars);

template <typename Scalar>
Scalar tol() {
  return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-12);
}

constexpr int kJ = 29;

template <typename Scalar>
StepSignals<Scalar> zeroed() {
  StepSignals<Scalar> s;  // every array is zero by default
  s.knee = {Scalar(0.3), Scalar(0.3)};
  return s;
}

// G1 sole corners (ankle frame): heel (−0.05, ±0.025), toe (0.12, ±0.03); feet at y = ±0.1.
template <typename Scalar>
void put_feet_flat(StepSignals<Scalar>& s) {
  const double cx[4] = {-0.05, -0.05, 0.12, 0.12};
  const double cy[4] = {0.025, -0.025, 0.03, -0.03};
  s.num_corners = 8;
  for (int foot = 0; foot < 2; ++foot)
    for (int c = 0; c < 4; ++c) {
      const int i = 4 * foot + c;
      s.p_WFc[static_cast<std::size_t>(i)] =
          Vec3<Scalar>(Scalar(cx[c]), Scalar((foot == 0 ? 0.1 : -0.1) + cy[c]), Scalar(0));
      s.corner_active[static_cast<std::size_t>(i)] = true;
    }
}

template <typename Scalar>
StepSignals<Scalar> standing_state() {
  StepSignals<Scalar> s = zeroed<Scalar>();
  s.terrain = Terrain::kFlat;
  s.h = Scalar(0.75);
  s.o = Scalar(1);
  s.p_WC = Vec3<Scalar>(Scalar(0.02), 0, Scalar(0.7));
  put_feet_flat(s);
  s.num_sites = 6;
  s.f_WS[0] = Vec3<Scalar>(0, 0, Scalar(163));
  s.f_WS[1] = Vec3<Scalar>(0, 0, Scalar(163));
  return s;
}

template <typename Scalar>
StepSignals<Scalar> lying_state() {
  StepSignals<Scalar> s = zeroed<Scalar>();
  s.terrain = Terrain::kFlat;
  s.h = Scalar(0.12);
  s.o = Scalar(0);
  s.p_WC = Vec3<Scalar>(Scalar(0.3), 0, Scalar(0.12));
  put_feet_flat(s);
  s.corner_active.fill(false);  // feet in the air
  s.num_sites = 6;
  for (int j = 2; j < 6; ++j) {
    s.p_WS[static_cast<std::size_t>(j)] = Vec3<Scalar>(Scalar(0.1 * j), Scalar(j % 2 ? 0.2 : -0.2), 0);
    s.f_WS[static_cast<std::size_t>(j)] = Vec3<Scalar>(0, 0, Scalar(70));
  }
  return s;
}

TYPED_TEST(PipelineTest, DefaultSignalsHaveZeroArrays) {
  using S = TypeParam;
  const StepSignals<S> s;
  for (const auto& v : s.p_WFc) EXPECT_EQ(v, Vec3<S>::Zero());
  for (const auto& v : s.p_WS) EXPECT_EQ(v, Vec3<S>::Zero());
  for (const auto& v : s.f_WS) EXPECT_EQ(v, Vec3<S>::Zero());
  for (const auto& v : s.v_WF) EXPECT_EQ(v, Vec3<S>::Zero());
  for (bool a : s.corner_active) EXPECT_FALSE(a);
}

TYPED_TEST(PipelineTest, StandingStateByHand) {
  using S = TypeParam;
  const PipelineParams<S> p;
  PotentialTracker<S> tracker(1);
  RewardBreakdown<S> b;
  unirelo::evaluate(standing_state<S>(), tracker, 0, p, b);
  // Support polygon x ∈ [−0.05, 0.12], |y| ≤ 0.13; CoM (0.02, 0): nearest edge is the heel line.
  EXPECT_NEAR(b.margin, S(0.07), tol<S>());
  EXPECT_EQ(b.n_c, 2);
  const double zeta = 1 / (1 + std::exp(-(20 * 0.25 + 8 * 0.3)));
  EXPECT_NEAR(b.zeta, S(zeta), tol<S>());
  EXPECT_EQ(b.knee_err, S(0));
  EXPECT_EQ(b.slip, S(0));
  EXPECT_EQ(b.down, S(0));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(b.errors[static_cast<std::size_t>(i)], S(0)) << i;
  EXPECT_EQ(b.energy, S(0));
  EXPECT_EQ(b.alpha, S(1));
  EXPECT_TRUE(b.viable);
  const double feas = (1 - zeta) * 0.5 * std::log(3.0) + zeta * 5 * 0.07;
  EXPECT_NEAR(b.feas, S(feas), tol<S>());
  EXPECT_EQ(b.potential, S(0));  // first step after construction: previous energy unknown
  EXPECT_NEAR(b.tcg, S(feas), tol<S>());
  EXPECT_NEAR(b.rise, S(4.5 * 0.75 / 0.78 + 1.0), tol<S>());
  EXPECT_NEAR(b.cmd, S(1.65), tol<S>());  // zero command, at rest: both kernels 1
  EXPECT_NEAR(b.task, S(1.65), tol<S>());  // α = 1: pure command tracking
  EXPECT_EQ(b.gates[0], S(0));
  EXPECT_EQ(b.gates[1], S(0));
  EXPECT_EQ(b.gates[2], S(1));
  EXPECT_EQ(b.reg_total, S(0));
  EXPECT_EQ(b.style, S(0));
  EXPECT_NEAR(b.total, S(1.65 + feas), tol<S>());
  // Stage 2: φ_gait = 1 gives r = 1 on the only active gate; the others are ignored.
  unirelo::apply_style(Vec3<S>(S(-5), S(-5), S(1)), p, b);
  EXPECT_EQ(b.style, S(1));
  EXPECT_NEAR(b.total, S(1.65 + feas + 1.0), tol<S>());
  // Second step from the same state: potential λ(E − γE) = 0 because E = 0.
  unirelo::evaluate(standing_state<S>(), tracker, 0, p, b);
  EXPECT_EQ(b.potential, S(0));
}

TYPED_TEST(PipelineTest, RetainRiseBlendReachesThePipeline) {
  using S = TypeParam;
  PipelineParams<S> p;
  p.task.blend = unirelo::TaskBlend::kRetainRise;
  PotentialTracker<S> tracker(2);
  RewardBreakdown<S> b;
  unirelo::evaluate(standing_state<S>(), tracker, 0, p, b);  // α = 1: R_rise + R_cmd
  EXPECT_EQ(b.alpha, S(1));
  EXPECT_NEAR(b.task, S(4.5 * 0.75 / 0.78 + 1.0 + 1.65), tol<S>());
  unirelo::evaluate(lying_state<S>(), tracker, 1, p, b);  // α = 0: R_rise alone, as Eq. (11)
  EXPECT_EQ(b.alpha, S(0));
  EXPECT_NEAR(b.task, S(4.5 * 0.12 / 0.78 + 0.5), tol<S>());
}

TYPED_TEST(PipelineTest, LyingStateByHand) {
  using S = TypeParam;
  const PipelineParams<S> p;
  PotentialTracker<S> tracker(1);
  RewardBreakdown<S> b;
  unirelo::evaluate(lying_state<S>(), tracker, 0, p, b);
  EXPECT_EQ(b.margin, S(-1));  // no active foot corner: SupportParams::empty_margin
  EXPECT_EQ(b.n_c, 4);
  const double zeta = 1 / (1 + std::exp(-(20 * (0.12 - 0.5) + 8 * (0 - 0.7))));
  EXPECT_NEAR(b.zeta, S(zeta), tol<S>());
  // E = 10 (0.01 + 1) + 5 (0.70 − 0.12) + 2 (0.9 − 0) = 14.8 ≥ E_norm → α = 0.
  EXPECT_NEAR(b.errors[unirelo::kErrMargin], S(1.01), tol<S>());
  EXPECT_NEAR(b.errors[unirelo::kErrHeight], S(0.58), tol<S>());
  EXPECT_NEAR(b.errors[unirelo::kErrUpright], S(0.9), tol<S>());
  EXPECT_NEAR(b.energy, S(14.8), tol<S>() * 10);
  EXPECT_EQ(b.alpha, S(0));
  EXPECT_FALSE(b.viable);
  const double feas = (1 - zeta) * 0.5 * std::log(5.0) + zeta * (5 * -1.0);
  EXPECT_NEAR(b.feas, S(feas), tol<S>());
  const double rise = 4.5 * 0.12 / 0.78 + 1.0 * 0.5;
  EXPECT_NEAR(b.rise, S(rise), tol<S>());
  EXPECT_NEAR(b.task, S(rise), tol<S>());  // α = 0: pure rising
  EXPECT_EQ(b.gates[0], S(1));
  EXPECT_EQ(b.gates[1], S(0));
  EXPECT_EQ(b.gates[2], S(0));
  unirelo::apply_style(Vec3<S>(S(1), S(1), S(1)), p, b);
  EXPECT_EQ(b.style, S(1));
  EXPECT_NEAR(b.total, S(rise + feas + 1.0), tol<S>());
  // With the non-foot sites in the support polygon the CoM (0.3, 0) is inside the sites' hull.
  PipelineParams<S> q;
  q.support.include_nonfoot_sites = true;
  RewardBreakdown<S> c;
  unirelo::evaluate(lying_state<S>(), tracker, 0, q, c);
  EXPECT_GT(c.margin, S(0));
  // The lying → standing transition: potential λ(E_lying − γ E_standing) = 2 · 14.8 (E_standing = 0).
  unirelo::evaluate(standing_state<S>(), tracker, 0, p, b);
  EXPECT_NEAR(b.potential, S(2 * (c.energy - 0.99 * 0)), tol<S>() * 100);
}

TYPED_TEST(PipelineTest, WithoutTcgZeroesFeasAndPotentialButKeepsAlpha) {
  using S = TypeParam;
  PipelineParams<S> with;
  PipelineParams<S> without;
  without.use_tcg = false;
  PotentialTracker<S> t1(1), t2(1);
  for (const auto& s : {lying_state<S>(), standing_state<S>(), lying_state<S>()}) {
    RewardBreakdown<S> a, b;
    unirelo::evaluate(s, t1, 0, with, a);
    unirelo::evaluate(s, t2, 0, without, b);
    EXPECT_EQ(b.feas, S(0));
    EXPECT_EQ(b.potential, S(0));
    EXPECT_EQ(b.tcg, S(0));
    EXPECT_EQ(b.energy, a.energy);
    EXPECT_EQ(b.alpha, a.alpha);
    EXPECT_EQ(b.margin, a.margin);
    EXPECT_EQ(b.task, a.task);
    EXPECT_EQ(b.gates, a.gates);
    EXPECT_NEAR(b.total, a.total - a.tcg, tol<S>() * 10);
  }
  // The step after lying → standing has a non-zero potential with TCG; the ablation must hide it.
  RewardBreakdown<S> a;
  unirelo::evaluate(standing_state<S>(), t1, 0, with, a);
  EXPECT_GT(a.potential, S(1));
}

// ------------------------------------------------------------------------------------------------
// Random states for the batched / threading checks.

template <typename Scalar>
struct RandomEnvs {
  std::vector<StepSignals<Scalar>> signals;
  std::vector<Scalar> joints;  // 5 arrays of kJ per env: q, qd, tau, action, prev_action
  std::vector<Scalar> lower, upper;
};

template <typename Scalar>
void fill_random(RandomEnvs<Scalar>& envs, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::bernoulli_distribution coin(0.5);
  std::uniform_int_distribution<int> terrain(0, 3);
  envs.signals.assign(static_cast<std::size_t>(n), zeroed<Scalar>());
  envs.joints.assign(static_cast<std::size_t>(n) * 5 * kJ, Scalar(0));
  envs.lower.assign(kJ, Scalar(-1.5));
  envs.upper.assign(kJ, Scalar(1.5));
  for (auto& v : envs.joints) v = static_cast<Scalar>(2 * u(rng));
  for (int e = 0; e < n; ++e) {
    StepSignals<Scalar>& s = envs.signals[static_cast<std::size_t>(e)];
    s.terrain = static_cast<Terrain>(terrain(rng));
    const double slope = s.terrain == Terrain::kSlope10 ? 10.0 : (s.terrain == Terrain::kSlope15 ? 15.0 : (s.terrain == Terrain::kGravel ? 3.0 * std::abs(u(rng)) : 0.0));
    const double yaw = 3.14 * u(rng);
    const double th = slope * M_PI / 180;
    s.n_W = Vec3<Scalar>(static_cast<Scalar>(-std::sin(th) * std::cos(yaw)), static_cast<Scalar>(-std::sin(th) * std::sin(yaw)),
                         static_cast<Scalar>(std::cos(th)));
    s.R_WB = Eigen::Quaternion<double>(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix().cast<Scalar>();
    s.h = static_cast<Scalar>(0.45 + 0.4 * u(rng));
    s.o = static_cast<Scalar>(u(rng));
    s.p_WC = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.5 + 0.3 * u(rng)).cast<Scalar>();
    s.v_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<Scalar>();
    s.w_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<Scalar>();
    s.command = Eigen::Vector3d(u(rng), 0.5 * u(rng), u(rng)).cast<Scalar>();
    s.num_corners = 8;
    for (int i = 0; i < 8; ++i) {
      s.p_WFc[static_cast<std::size_t>(i)] = Eigen::Vector3d(0.15 * u(rng), 0.15 * u(rng), 0.01 * u(rng)).cast<Scalar>();
      s.corner_active[static_cast<std::size_t>(i)] = coin(rng);
    }
    s.num_sites = 8;
    for (int j = 0; j < 8; ++j) {
      s.p_WS[static_cast<std::size_t>(j)] = Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), 0.0).cast<Scalar>();
      s.f_WS[static_cast<std::size_t>(j)] = Eigen::Vector3d(10 * u(rng), 10 * u(rng), 60 * u(rng) + 30).cast<Scalar>();
    }
    s.v_WF[0] = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng)).cast<Scalar>();
    s.v_WF[1] = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng)).cast<Scalar>();
    s.knee = {static_cast<Scalar>(0.5 + 0.6 * u(rng)), static_cast<Scalar>(0.5 + 0.6 * u(rng))};
    s.num_joints = kJ;
    Scalar* base = envs.joints.data() + static_cast<std::size_t>(e) * 5 * kJ;
    s.q = base;
    s.qd = base + kJ;
    s.tau = base + 2 * kJ;
    s.action = base + 3 * kJ;
    s.prev_action = base + 4 * kJ;
    s.q_lower = envs.lower.data();
    s.q_upper = envs.upper.data();
    s.num_undesired_contacts = coin(rng) ? 1 : 0;
  }
}

template <typename Scalar>
bool same_bits(const Scalar* a, const Scalar* b, int n) {
  return std::memcmp(a, b, sizeof(Scalar) * static_cast<std::size_t>(n)) == 0;
}

TYPED_TEST(PipelineTest, BatchedEqualsPerEnvBitwise) {
  using S = TypeParam;
  constexpr int kRows = unirelo::kRewardRows;
  std::mt19937 rng(4242);
  const int n = 257;
  for (const auto mode : {unirelo::GateMode::kContinuous, unirelo::GateMode::kHard, unirelo::GateMode::kSingle}) {
    PipelineParams<S> p;
    p.gate_mode = mode;
    p.support.include_nonfoot_sites = mode == unirelo::GateMode::kHard;
    PotentialTracker<S> batch_tracker(n), env_tracker(n);
    std::vector<S> out(static_cast<std::size_t>(kRows) * n, S(-7));
    std::vector<S> phi(3 * static_cast<std::size_t>(n));
    RandomEnvs<S> envs;
    int nontrivial_alpha = 0;
    for (int step = 0; step < 3; ++step) {
      fill_random(envs, n, rng);
      for (auto& v : phi) v = static_cast<S>(std::uniform_real_distribution<double>(-1.5, 3.5)(rng));
      unirelo::RewardMatrixMap<S> om(out.data(), kRows, n);
      unirelo::evaluate_batch(envs.signals.data(), 0, n, batch_tracker, p, om);
      unirelo::apply_style_batch(unirelo::PhiMatrixMap<S>(phi.data(), 3, n), 0, n, p, om);
      for (int e = 0; e < n; ++e) {
        RewardBreakdown<S> b;
        unirelo::evaluate(envs.signals[static_cast<std::size_t>(e)], env_tracker, e, p, b);
        unirelo::apply_style(Vec3<S>(phi[3 * e], phi[3 * e + 1], phi[3 * e + 2]), p, b);
        S col[kRows];
        b.write_column(col);
        ASSERT_TRUE(same_bits(col, out.data() + static_cast<std::size_t>(e) * kRows, kRows)) << "env " << e << " step " << step;
        if (b.alpha > S(0) && b.alpha < S(1)) ++nontrivial_alpha;
        if (step > 0) {
          EXPECT_NE(b.potential, S(0));
        }
      }
    }
    EXPECT_GT(nontrivial_alpha, 20);  // the random states reach the interesting part of α
  }
}

// Structure-of-arrays buffers built from an AoS batch (the independent path: plain loops).
template <typename Scalar>
struct SoaBuffers {
  std::vector<std::uint8_t> terrain, corner_active;
  std::vector<Scalar> n_W, g_W, R_WB, h, o, p_WC, v_WR, w_WR, p_WFc, f_WS, p_WS, v_WF, knee, command;
  std::vector<int> num_corners, num_sites, contacts;
  std::vector<Scalar> q, qd, tau, action, prev_action;
  unirelo::BatchSignalsView<Scalar> view;

  explicit SoaBuffers(const RandomEnvs<Scalar>& envs) {
    const int n = static_cast<int>(envs.signals.size());
    auto push3 = [](std::vector<Scalar>& dst, const Vec3<Scalar>& v) {
      for (int k = 0; k < 3; ++k) dst.push_back(v[k]);
    };
    for (const auto& s : envs.signals) {
      terrain.push_back(static_cast<std::uint8_t>(s.terrain));
      push3(n_W, s.n_W);
      push3(g_W, s.g_W);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) R_WB.push_back(s.R_WB(r, c));
      h.push_back(s.h);
      o.push_back(s.o);
      push3(p_WC, s.p_WC);
      push3(v_WR, s.v_WR);
      push3(w_WR, s.w_WR);
      for (int i = 0; i < 8; ++i) {
        push3(p_WFc, s.p_WFc[static_cast<std::size_t>(i)]);
        corner_active.push_back(s.corner_active[static_cast<std::size_t>(i)] ? 1 : 0);
      }
      for (int j = 0; j < 16; ++j) {
        push3(f_WS, s.f_WS[static_cast<std::size_t>(j)]);
        push3(p_WS, s.p_WS[static_cast<std::size_t>(j)]);
      }
      push3(v_WF, s.v_WF[0]);
      push3(v_WF, s.v_WF[1]);
      knee.push_back(s.knee[0]);
      knee.push_back(s.knee[1]);
      push3(command, s.command);
      num_corners.push_back(s.num_corners);
      num_sites.push_back(s.num_sites);
      contacts.push_back(s.num_undesired_contacts);
      for (int j = 0; j < kJ; ++j) {
        q.push_back(s.q[j]);
        qd.push_back(s.qd[j]);
        tau.push_back(s.tau[j]);
        action.push_back(s.action[j]);
        prev_action.push_back(s.prev_action[j]);
      }
    }
    view.num_envs = n;
    view.terrain = terrain.data();
    view.n_W = n_W.data();
    view.g_W = g_W.data();
    view.R_WB = R_WB.data();
    view.h = h.data();
    view.o = o.data();
    view.p_WC = p_WC.data();
    view.v_WR = v_WR.data();
    view.w_WR = w_WR.data();
    view.p_WFc = p_WFc.data();
    view.corner_active = corner_active.data();
    view.f_WS = f_WS.data();
    view.p_WS = p_WS.data();
    view.v_WF = v_WF.data();
    view.knee = knee.data();
    view.command = command.data();
    view.num_corners = num_corners.data();
    view.num_sites = num_sites.data();
    view.num_undesired_contacts = contacts.data();
    view.num_joints = kJ;
    view.q = q.data();
    view.qd = qd.data();
    view.tau = tau.data();
    view.action = action.data();
    view.prev_action = prev_action.data();
    view.q_lower = envs.lower.data();
    view.q_upper = envs.upper.data();
  }
};

TYPED_TEST(PipelineTest, SoaViewAndAccessorBatchesEqualAosBitwise) {
  using S = TypeParam;
  constexpr int kRows = unirelo::kRewardRows;
  std::mt19937 rng(777);
  const int n = 130;
  for (const bool sites : {false, true}) {
    PipelineParams<S> p;
    p.support.include_nonfoot_sites = sites;
    PotentialTracker<S> t_aos(n), t_soa(n), t_by(n);
    std::vector<S> aos(static_cast<std::size_t>(kRows) * n), soa(aos.size(), S(3)), by(aos.size(), S(4));
    RandomEnvs<S> envs;
    for (int step = 0; step < 2; ++step) {
      fill_random(envs, n, rng);
      const SoaBuffers<S> buf(envs);
      unirelo::evaluate_batch(envs.signals.data(), 0, n, t_aos, p, unirelo::RewardMatrixMap<S>(aos.data(), kRows, n));
      unirelo::evaluate_batch(buf.view, 0, n, t_soa, p, unirelo::RewardMatrixMap<S>(soa.data(), kRows, n));
      // Accessor form, e.g. for StepSignals embedded in a simulator's per-env struct.
      std::vector<const StepSignals<S>*> ptrs;
      for (const auto& s : envs.signals) ptrs.push_back(&s);
      unirelo::evaluate_batch_by<S>([&](int e) -> const StepSignals<S>& { return *ptrs[static_cast<std::size_t>(e)]; },
                                    0, n, t_by, p, unirelo::RewardMatrixMap<S>(by.data(), kRows, n));
      ASSERT_TRUE(same_bits(aos.data(), soa.data(), kRows * n)) << "step " << step << " sites " << sites;
      ASSERT_TRUE(same_bits(aos.data(), by.data(), kRows * n)) << "step " << step << " sites " << sites;
    }
  }
  // Optional fields left null take the StepSignals defaults; required ones must be present.
  RandomEnvs<S> envs;
  fill_random(envs, 3, rng);
  SoaBuffers<S> buf(envs);
  PotentialTracker<S> t(3);
  std::vector<S> out(static_cast<std::size_t>(kRows) * 3);
  unirelo::RewardMatrixMap<S> om(out.data(), kRows, 3);
  auto v = buf.view;
  v.g_W = nullptr;
  v.num_corners = nullptr;
  v.q = nullptr;
  EXPECT_NO_THROW(unirelo::evaluate_batch(v, 0, 3, t, PipelineParams<S>{}, om));
  StepSignals<S> g;
  unirelo::gather(v, 1, g);
  EXPECT_EQ(g.g_W, Vec3<S>(0, 0, S(-9.81)));
  EXPECT_EQ(g.num_corners, unirelo::kMaxFootCorners);
  EXPECT_EQ(g.q, nullptr);
  EXPECT_EQ(g.qd, buf.qd.data() + kJ);
  v.knee = nullptr;
  EXPECT_THROW(unirelo::evaluate_batch(v, 0, 3, t, PipelineParams<S>{}, om), std::invalid_argument);
  EXPECT_NO_THROW(unirelo::evaluate_batch(v, 1, 1, t, PipelineParams<S>{}, om));
  v = buf.view;
  EXPECT_THROW(unirelo::evaluate_batch(v, 0, 4, t, PipelineParams<S>{}, om), std::invalid_argument);
}

TYPED_TEST(PipelineTest, ColumnRoundTripAndRowLayout) {
  using S = TypeParam;
  using B = RewardBreakdown<S>;
  RewardBreakdown<S> b;
  PotentialTracker<S> t(1);
  unirelo::evaluate(lying_state<S>(), t, 0, PipelineParams<S>{}, b);
  unirelo::apply_style(Vec3<S>(S(0.5), S(0.2), S(2)), PipelineParams<S>{}, b);
  S col[B::kRows];
  b.write_column(col);
  EXPECT_EQ(col[B::kRowMargin], b.margin);
  EXPECT_EQ(col[B::kRowNumContacts], S(b.n_c));
  EXPECT_EQ(col[B::kRowErrors + unirelo::kErrUpright], b.errors[unirelo::kErrUpright]);
  EXPECT_EQ(col[B::kRowAlpha], b.alpha);
  EXPECT_EQ(col[B::kRowGates], b.gates[0]);
  EXPECT_EQ(col[B::kRowStyle], b.style);
  EXPECT_EQ(col[B::kRowTotal], b.total);
  const RewardBreakdown<S> r = B::read_column(col);
  S col2[B::kRows];
  r.write_column(col2);
  EXPECT_TRUE(same_bits(col, col2, B::kRows));
  EXPECT_EQ(r.n_c, b.n_c);
  EXPECT_EQ(r.viable, b.viable);
}

TYPED_TEST(PipelineTest, ReadColumnIsSafeOnColumnsNotWrittenByWriteColumn) {
  // The count row used to be cast to int directly: NaN or a huge value was undefined behaviour (and
  // gave INT_MIN on x86), and a NaN "viable" row read as viable.
  using S = TypeParam;
  using B = RewardBreakdown<S>;
  S col[B::kRows];
  for (S& x : col) x = S(0);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const struct {
    S in;
    int out;
  } cases[] = {{nan, 0}, {-nan, 0}, {-inf, 0}, {S(-3), 0}, {S(0), 0}, {S(2.9999), 3}, {S(3), 3}, {S(3.4), 3},
               {S(1e9), 1000000000}, {S(3e9), std::numeric_limits<int>::max()}, {S(1e30), std::numeric_limits<int>::max()},
               {inf, std::numeric_limits<int>::max()}};
  for (const auto& c : cases) {
    col[B::kRowNumContacts] = c.in;
    EXPECT_EQ(B::read_column(col).n_c, c.out) << c.in;
  }
  col[B::kRowViable] = nan;
  EXPECT_FALSE(B::read_column(col).viable);
  col[B::kRowViable] = S(1);
  EXPECT_TRUE(B::read_column(col).viable);
  col[B::kRowViable] = S(0);
  EXPECT_FALSE(B::read_column(col).viable);
}

TYPED_TEST(PipelineTest, TwoThreadsOnDisjointRangesEqualSerial) {
  using S = TypeParam;
  constexpr int kRows = unirelo::kRewardRows;
  std::mt19937 rng(31337);
  const int n = 512;
  const PipelineParams<S> p;
  PotentialTracker<S> serial_t(n), threaded_t(n);
  std::vector<S> serial(static_cast<std::size_t>(kRows) * n), threaded(static_cast<std::size_t>(kRows) * n);
  std::vector<S> phi(3 * static_cast<std::size_t>(n), S(0.7));
  RandomEnvs<S> envs;
  for (int step = 0; step < 3; ++step) {
    fill_random(envs, n, rng);
    unirelo::RewardMatrixMap<S> so(serial.data(), kRows, n), to(threaded.data(), kRows, n);
    const unirelo::PhiMatrixMap<S> pm(phi.data(), 3, n);
    unirelo::evaluate_batch(envs.signals.data(), 0, n, serial_t, p, so);
    unirelo::apply_style_batch(pm, 0, n, p, so);
    auto work = [&](int begin, int end) {
      unirelo::evaluate_batch(envs.signals.data(), begin, end, threaded_t, p, to);
      unirelo::apply_style_batch(pm, begin, end, p, to);
    };
    std::thread a(work, 0, 200);
    std::thread b(work, 200, n);
    a.join();
    b.join();
    ASSERT_TRUE(same_bits(serial.data(), threaded.data(), kRows * n)) << "step " << step;
  }
}

TYPED_TEST(PipelineTest, BatchRejectsBadRanges) {
  using S = TypeParam;
  constexpr int kRows = unirelo::kRewardRows;
  std::vector<S> out(static_cast<std::size_t>(kRows) * 4);
  std::vector<S> phi(12);
  RandomEnvs<S> envs;
  std::mt19937 rng(1);
  fill_random(envs, 4, rng);
  PotentialTracker<S> t(4), small(2);
  const PipelineParams<S> p;
  unirelo::RewardMatrixMap<S> om(out.data(), kRows, 4);
  EXPECT_THROW(unirelo::evaluate_batch(envs.signals.data(), 0, 5, t, p, om), std::invalid_argument);
  EXPECT_THROW(unirelo::evaluate_batch(envs.signals.data(), 3, 2, t, p, om), std::invalid_argument);
  EXPECT_THROW(unirelo::evaluate_batch(envs.signals.data(), -1, 2, t, p, om), std::invalid_argument);
  EXPECT_THROW(unirelo::evaluate_batch(envs.signals.data(), 0, 4, small, p, om), std::invalid_argument);
  EXPECT_THROW(unirelo::evaluate_batch<S>(nullptr, 0, 4, t, p, om), std::invalid_argument);
  EXPECT_NO_THROW(unirelo::evaluate_batch<S>(nullptr, 2, 2, t, p, om));
  EXPECT_THROW(unirelo::apply_style_batch(unirelo::PhiMatrixMap<S>(phi.data(), 3, 3), 0, 4, p, om),
               std::invalid_argument);
}

TYPED_TEST(PipelineTest, ValidateRejectsBadParams) {
  using S = TypeParam;
  PipelineParams<S> p;
  EXPECT_NO_THROW(unirelo::validate(p));
  EXPECT_NO_THROW(p.validate());
  p.rho = S(-1);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.support.empty_margin = S(1);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  p = {};
  p.feasibility.w_c = S(-1);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  p = {};
  p.energy.e_norm = S(0);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
}

}  // namespace
