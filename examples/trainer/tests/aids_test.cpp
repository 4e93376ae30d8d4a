// aids_test.cpp — the torch-free rooms of the get-up aids: the start policy (draw order, clip
// starts and their phase curriculum), HoST's assist schedule and the per-label episode log. Each
// aid that is off must draw nothing and change nothing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "assist.hpp"
#include "g1_common/joint_names.hpp"
#include "posture_cost.hpp"
#include "tracking_cost.hpp"
#include "episode_log.hpp"
#include "start_policy.hpp"
#include "trainer/fake_env.hpp"
#ifdef UNIRELO_TRAINER_HAS_PIPELINE
#include "trainer/library_reward.hpp"
#ifdef UNIRELO_TRAINER_HAS_PIPELINE
#include "unirelo/pipeline.hpp"
#endif
#endif

namespace {

using namespace trainer;

TrainConfig base() {
  TrainConfig c;
  c.env.backend = "fake";
  c.env.num_envs = 2;
  c.env.terrains = {"flat", "gravel"};
  return c;
}

TEST(StartPolicy, AidsOffDrawExactlyWhatThePaperSettingDraws) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  StartPolicy a(cfg, env);
  cfg.start.phase_min = 0.5;  // curriculum settings without clip starts change nothing
  cfg.assist.force = 0;
  StartPolicy b(cfg, env);
  Rng ra(7), rb(7);
  for (int k = 0; k < 200; ++k) {
    const auto sa = a.draw(ra, ra.next()), sb = b.draw(rb, rb.next());
    EXPECT_EQ(sa.request.template_index, sb.request.template_index);
    EXPECT_EQ(sa.request.command, sb.request.command);
    EXPECT_EQ(sa.request.clip, -1);
    EXPECT_EQ(sa.kind, StartKind::kTemplate);
  }
  EXPECT_EQ(ra.state(), rb.state());
}

TEST(StartPolicy, ClipStartsDrawPhasesAboveTheCurriculumFloor) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  cfg.start.clip_fraction = 0.5;
  cfg.start.phase_min = 0.8;
  StartPolicy p(cfg, env);
  Rng r(3);
  int clips = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const auto s = p.draw(r, r.next());
    if (s.kind != StartKind::kClip) continue;
    ++clips;
    EXPECT_GE(s.request.phase, 0.8);
    EXPECT_LE(s.request.phase, 1.0);
    EXPECT_GE(s.request.clip, 0);
    EXPECT_LT(s.request.clip, env.num_start_clips());
    EXPECT_EQ(p.label(s), "clip");
  }
  EXPECT_NEAR(static_cast<double>(clips) / n, 0.5, 0.03);  // binomial sd 0.008
}

TEST(StartPolicy, PhaseBandKeepsDrawsNearTheFloor) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  cfg.start.clip_fraction = 1.0;
  cfg.start.phase_min = 0.5;
  cfg.start.phase_band = 0.2;
  StartPolicy p(cfg, env);
  Rng r(11);
  double lo = 1, hi = 0, sum = 0;
  int n = 0;
  for (int k = 0; k < 4000; ++k) {
    const auto s = p.draw(r, r.next());
    ASSERT_EQ(s.kind, StartKind::kClip);
    lo = std::min(lo, s.request.phase);
    hi = std::max(hi, s.request.phase);
    sum += s.request.phase;
    ++n;
  }
  EXPECT_GE(lo, 0.5);
  EXPECT_LE(hi, 0.7);
  EXPECT_GT(hi, 0.69);                  // the band is used up to its top
  EXPECT_NEAR(sum / n, 0.6, 0.005);     // uniform on [0.5, 0.7]: sd of the mean 0.0009
  cfg.start.phase_min = 0.9;            // a band past the clip's end is cut at phase 1
  StartPolicy q(cfg, env);
  for (int k = 0; k < 500; ++k) {
    const auto s = q.draw(r, r.next());
    EXPECT_GE(s.request.phase, 0.9);
    EXPECT_LE(s.request.phase, 1.0);
  }
}

TEST(StartPolicy, BelowFloorStartsCoverTheUnreachedPhasesAndLeaveTheCurriculumAlone) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  cfg.start.clip_fraction = 1.0;
  cfg.start.phase_min = 0.6;
  cfg.start.phase_band = 0.2;
  cfg.start.below_floor = 0.25;
  cfg.start.window = 8;
  StartPolicy p(cfg, env);
  ASSERT_NE(std::find(p.labels().begin(), p.labels().end(), "clip_low"), p.labels().end());
  Rng r(5);
  const int n = 8000;
  int low = 0;
  double low_sum = 0, low_max = 0;
  for (int k = 0; k < n; ++k) {
    const auto s = p.draw(r, r.next());
    if (s.kind == StartKind::kClipBelow) {
      ++low;
      low_sum += s.request.phase;
      low_max = std::max(low_max, s.request.phase);
      EXPECT_GE(s.request.phase, 0.0);
      EXPECT_LT(s.request.phase, 0.6);
      EXPECT_EQ(p.label(s), "clip_low");
    } else {
      ASSERT_EQ(s.kind, StartKind::kClip);
      EXPECT_GE(s.request.phase, 0.6);
      EXPECT_LE(s.request.phase, 0.8);
    }
  }
  EXPECT_NEAR(static_cast<double>(low) / n, 0.25, 0.015);  // binomial sd 0.005
  EXPECT_NEAR(low_sum / low, 0.3, 0.01);                   // uniform on [0, 0.6): sd of the mean 0.004
  EXPECT_GT(low_max, 0.59);
  // Below-floor outcomes, however good or bad, do not move the floor.
  EpisodeStart below;
  below.kind = StartKind::kClipBelow;
  for (int k = 0; k < 64; ++k) p.report(below, false, false, 0.0, 500);
  EXPECT_DOUBLE_EQ(p.phase_min(), 0.6);
  for (int k = 0; k < 64; ++k) p.report(below, true, true, 0.0, 500);
  EXPECT_DOUBLE_EQ(p.phase_min(), 0.6);
  // Off (the default): no "clip_low" label, so the log columns stay those of the paper setting.
  cfg.start.below_floor = 0;
  StartPolicy q(cfg, env);
  EXPECT_EQ(std::find(q.labels().begin(), q.labels().end(), "clip_low"), q.labels().end());
}

TEST(StartPolicy, PhaseCurriculumFollowsSuccessWithinItsBounds) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  cfg.start.clip_fraction = 1.0;
  cfg.start.phase_min = 0.85;
  cfg.start.phase_floor = 0.7;
  cfg.start.phase_step = 0.05;
  cfg.start.window = 4;
  cfg.start.promote = 0.75;
  cfg.start.demote = 0.25;
  StartPolicy p(cfg, env);
  EpisodeStart clip;
  clip.kind = StartKind::kClip;
  auto window = [&](int successes) {
    for (int k = 0; k < 4; ++k) p.report(clip, true, k < successes, 0.0, 500);
  };
  window(3);  // 75 % >= promote: one step down
  EXPECT_NEAR(p.phase_min(), 0.80, 1e-12);
  window(2);  // between demote and promote: unchanged
  EXPECT_NEAR(p.phase_min(), 0.80, 1e-12);
  for (int k = 0; k < 10; ++k) window(4);
  EXPECT_NEAR(p.phase_min(), 0.70, 1e-12);  // never below the floor
  window(0);
  EXPECT_NEAR(p.phase_min(), 0.75, 1e-12);
  for (int k = 0; k < 10; ++k) window(0);
  EXPECT_NEAR(p.phase_min(), 0.85, 1e-12);  // never above the start
  // template outcomes feed TPP, not the curriculum
  EpisodeStart tmpl;
  for (int k = 0; k < 40; ++k) p.report(tmpl, true, true, 1.0, 500);
  EXPECT_NEAR(p.phase_min(), 0.85, 1e-12);
  EXPECT_GT(p.sampler().visits(0, 0), 0);
  // state round trip
  StartPolicy q(cfg, env);
  q.load(p.save(), "test");
  EXPECT_DOUBLE_EQ(q.phase_min(), p.phase_min());
  EXPECT_THROW(q.load(p.save().substr(0, 10), "test"), std::runtime_error);
}

TEST(StartPolicy, ClipStartsNeedClips) {
  struct NoClips final : TrainEnv {  // an env without get-up clips
    FakeEnv inner{1, 2, 1};
    int num_envs() const override { return 1; }
    int obs_dim() const override { return inner.obs_dim(); }
    int action_dim() const override { return 2; }
    int amp_dim() const override { return 2; }
    int num_templates() const override { return 3; }
    double control_dt() const override { return 0.02; }
    const StepResult& reset(int e, const ResetRequest& r) override { return inner.reset(e, r); }
    const StepResult& step(const float* a, const Wrench* w) override { return inner.step(a, w); }
    const StepResult& result() const override { return inner.result(); }
    long total_blowups() const override { return 0; }
    std::string policy_metadata_json() const override { return "{}"; }
  } env;
  auto cfg = base();
  cfg.start.clip_fraction = 0.3;
  EXPECT_THROW(StartPolicy(cfg, env), std::runtime_error);
}

TEST(AssistSchedule, WindowByHandAndGeometricDecay) {
  AssistConfig c;
  c.force = 200;
  c.full_height = 0.4;
  c.off_height = 0.6;
  c.decay = 0.5;
  c.promote = 0.5;
  c.window = 2;
  c.min_scale = 0.2;
  AssistSchedule a(c);
  ASSERT_TRUE(a.active());
  EXPECT_DOUBLE_EQ(a.wrench(0.1).force_W[2], 200.0);
  EXPECT_DOUBLE_EQ(a.wrench(0.4).force_W[2], 200.0);
  EXPECT_NEAR(a.wrench(0.5).force_W[2], 100.0, 1e-9);  // halfway through the fade
  EXPECT_DOUBLE_EQ(a.wrench(0.6).force_W[2], 0.0);
  EXPECT_DOUBLE_EQ(a.wrench(0.9).force_W[2], 0.0);
  EXPECT_DOUBLE_EQ(a.wrench(std::nan("")).force_W[2], 0.0);
  EXPECT_EQ(a.wrench(0.1).force_W[0], 0.0);
  a.report(true);
  a.report(false);  // 50 % >= promote
  EXPECT_DOUBLE_EQ(a.scale(), 0.5);
  a.report(false);
  a.report(false);
  EXPECT_DOUBLE_EQ(a.scale(), 0.5);
  a.report(true);
  a.report(true);
  EXPECT_DOUBLE_EQ(a.scale(), 0.25);
  a.report(true);
  a.report(true);  // 0.125 < min_scale: off for good
  EXPECT_FALSE(a.active());
  EXPECT_DOUBLE_EQ(a.wrench(0.1).force_W[2], 0.0);
  a.rearm(0.5);  // a spent pull comes back with a fresh window
  EXPECT_TRUE(a.active());
  EXPECT_DOUBLE_EQ(a.scale(), 0.5);
  EXPECT_DOUBLE_EQ(a.wrench(0.1).force_W[2], 100.0);
  a.report(true);  // the window restarted: one report decides nothing
  EXPECT_DOUBLE_EQ(a.scale(), 0.5);
  EXPECT_THROW(a.rearm(0.0), std::invalid_argument);
  EXPECT_THROW(a.rearm(1.5), std::invalid_argument);
  EXPECT_THROW(a.rearm(std::nan("")), std::invalid_argument);
  AssistSchedule off(AssistConfig{});
  off.rearm(1.0);  // no force configured: stays off
  EXPECT_FALSE(off.active());
  EXPECT_FALSE(off.active());
  EXPECT_DOUBLE_EQ(off.wrench(0.1).force_W[2], 0.0);
}

// assist.demote: a window below it grows the scale back by 1/decay up to 1, a window between
// demote and promote leaves it, and min_scale is a floor instead of the off switch.
TEST(AssistSchedule, DemoteGrowsThePullBackAndKeepsItAtTheFloor) {
  AssistConfig c;
  c.force = 300;
  c.decay = 0.5;
  c.promote = 0.75;
  c.demote = 0.25;
  c.window = 4;
  c.min_scale = 0.2;
  AssistSchedule a(c);
  auto window = [&](int ok) {
    for (int k = 0; k < 4; ++k) a.report(k < ok);
  };
  window(0);  // 0 % < demote at full scale: stays 1
  EXPECT_DOUBLE_EQ(a.scale(), 1.0);
  window(3);  // 75 %: 0.5
  EXPECT_DOUBLE_EQ(a.scale(), 0.5);
  window(3);  // 0.25
  EXPECT_DOUBLE_EQ(a.scale(), 0.25);
  window(2);  // 50 %, between demote and promote: unchanged
  EXPECT_DOUBLE_EQ(a.scale(), 0.25);
  window(4);  // 0.125 < min_scale: held at the floor, still on
  EXPECT_TRUE(a.active());
  EXPECT_DOUBLE_EQ(a.scale(), 0.2);
  EXPECT_DOUBLE_EQ(a.wrench(0.1).force_W[2], 60.0);
  window(4);
  EXPECT_DOUBLE_EQ(a.scale(), 0.2);
  window(0);  // the rises failed: 0.4
  EXPECT_DOUBLE_EQ(a.scale(), 0.4);
  window(1);  // 25 % is not below demote: unchanged
  EXPECT_DOUBLE_EQ(a.scale(), 0.4);
  window(0);
  window(0);  // 0.8, then capped at 1
  EXPECT_DOUBLE_EQ(a.scale(), 1.0);
  // The state round trip keeps the grown scale.
  ByteWriter w;
  a.save(w);
  AssistSchedule b(c);
  const std::string bytes = w.take();
  ByteReader r(bytes, "assist");
  b.load(r);
  EXPECT_DOUBLE_EQ(b.scale(), 1.0);
}

TEST(EpisodeLog, SuccessPerLabelOverTheLastHundred) {
  EpisodeLog log;
  for (int k = 0; k < 150; ++k) log.push("prone", 1.0, 10, true, k >= 100);  // the last 100: 50 kept up
  for (int k = 0; k < 4; ++k) log.push("side", 2.0, 20, k < 2, k == 0);
  EXPECT_DOUBLE_EQ(log.success("prone"), 0.5);
  EXPECT_DOUBLE_EQ(log.success("side"), 0.25);
  EXPECT_TRUE(std::isnan(log.success("supine")));
  EXPECT_TRUE(fallen(0.3, 1.0));
  EXPECT_TRUE(fallen(0.7, 0.4));
  EXPECT_TRUE(fallen(std::nan(""), 1.0));
  EXPECT_FALSE(fallen(0.7, 0.9));
  // At the thresholds (h_fall 0.40 m, o_fall 0.5): exactly at is not a fall, one ulp below is.
  EXPECT_FALSE(fallen(0.40, 0.5));
  EXPECT_TRUE(fallen(std::nextafter(0.40, 0.0), 0.5));
  EXPECT_TRUE(fallen(0.40, std::nextafter(0.5, 0.0)));
  EXPECT_FALSE(fallen(std::nextafter(0.40, 1.0), std::nextafter(0.5, 1.0)));
  EXPECT_TRUE(fallen(0.7, std::nan("")));
  ByteWriter w;
  log.save(w);
  const std::string bytes = w.take();
  ByteReader r(bytes, "log");
  EpisodeLog back;
  back.load(r);
  EXPECT_DOUBLE_EQ(back.success("side"), 0.25);
  EXPECT_DOUBLE_EQ(back.mean_return(), log.mean_return());
}

#ifdef UNIRELO_TRAINER_HAS_PIPELINE
TEST(LibraryReward, TrackingKernelWidthAndScaleReachTheLibrary) {
  // Standing still (v = 0, ω = 0) under Protocol B's command u = (0.25 m/s, 0, 0), upright.
  unirelo::StepSignals<double> s;
  s.h = 0.78;
  s.command = {0.25, 0.0, 0.0};
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  auto cmd_of = [&](double sigma_lin, double scale, double lin = 1.0, double yaw = 1.0) {
    auto cfg = base();
    cfg.reward.sigma_lin = sigma_lin;
    cfg.reward.cmd_scale = scale;
    cfg.reward.lin_scale = lin;
    cfg.reward.yaw_scale = yaw;
    auto r = make_library_reward(1, cfg);
    const auto names = r->term_names();
    const auto it = std::find(names.begin(), names.end(), "cmd");
    EXPECT_NE(it, names.end());
    r->evaluate(step);
    return r->term(0, static_cast<int>(it - names.begin()));
  };
  // By hand: R_cmd = k (0.65 exp(−0.25²/σ_v) + 1.0 exp(0)).
  EXPECT_NEAR(cmd_of(0.25, 1.0), 0.65 * std::exp(-0.0625 / 0.25) + 1.0, 1e-12);  // the defaults (paper weights)
  EXPECT_NEAR(cmd_of(0.05, 1.0), 0.65 * std::exp(-0.0625 / 0.05) + 1.0, 1e-12);
  EXPECT_NEAR(cmd_of(0.05, 3.0), 3.0 * (0.65 * std::exp(-0.0625 / 0.05) + 1.0), 1e-12);
  // reward.lin_scale multiplies the linear term only: k (l 0.65 exp(−0.25²/σ_v) + 1.0).
  EXPECT_NEAR(cmd_of(0.25, 1.0, 8.0), 8.0 * 0.65 * std::exp(-0.0625 / 0.25) + 1.0, 1e-12);
  EXPECT_NEAR(cmd_of(0.25, 2.0, 4.0), 2.0 * (4.0 * 0.65 * std::exp(-0.0625 / 0.25) + 1.0), 1e-12);
  // reward.yaw_scale multiplies the yaw term only: k (l 0.65 exp(−0.25²/σ_v) + y 1.0).
  EXPECT_NEAR(cmd_of(0.25, 1.0, 8.0, 2.5), 8.0 * 0.65 * std::exp(-0.0625 / 0.25) + 2.5, 1e-12);
  EXPECT_NEAR(cmd_of(0.25, 2.0, 1.0, 3.0), 2.0 * (0.65 * std::exp(-0.0625 / 0.25) + 3.0), 1e-12);
}

// The method's open numbers are config keys whose defaults are the library's: a recipe that sets
// none trains with exactly the library's reward.
TEST(LibraryReward, MethodKeysDefaultToTheLibrarysParameters) {
  const MethodConfig m;
  const unirelo::FeasibilityParams<double> f;
  const unirelo::EnergyParams<double> e;
  const unirelo::TcgParams<double> t;
  EXPECT_EQ(m.w_c, f.w_c);
  EXPECT_EQ(m.w_m, f.w_m);
  EXPECT_EQ(m.w_k, f.w_k);
  EXPECT_EQ(m.w_s, f.w_s);
  EXPECT_EQ(m.w_d, f.w_d);
  EXPECT_EQ(m.f_n_min, f.f_n_min);
  EXPECT_EQ(m.zeta_k_h, f.k_h);
  EXPECT_EQ(m.zeta_h_s, f.h_s);
  EXPECT_EQ(m.zeta_k_o, f.k_o);
  EXPECT_EQ(m.zeta_o_s, f.o_s);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(m.beta[static_cast<std::size_t>(i)], e.beta[i]) << "beta " << i;
  EXPECT_EQ(m.m_star, e.m_star);
  EXPECT_EQ(m.h_star, e.h_star);
  EXPECT_EQ(m.o_star, e.o_star);
  EXPECT_EQ(m.e_tol, e.e_tol);
  EXPECT_EQ(m.e_norm, e.e_norm);
  EXPECT_EQ(m.lambda_pot, t.lambda_pot);
}

// method.w_c and method.lambda_pot reach R^feas and the potential term: a robot lying on its back
// with four loaded sites, stepped twice, under two values of each key. By hand from the logged ζ
// and n^c: R^feas(a) − R^feas(b) = (1 − ζ)(a − b) log(1 + n^c) (Eq. 8, the support terms of a
// robot without foot corners are the same under both), and the potential term is linear in λ_pot.
TEST(LibraryReward, MethodKeysReachTheFeasibilityRewardAndThePotential) {
  unirelo::StepSignals<double> s;
  s.h = 0.12;
  s.o = 0.05;
  s.num_sites = 4;
  for (int j = 0; j < 4; ++j) {
    s.p_WS[static_cast<std::size_t>(j)] = unirelo::Vec3<double>(0.1 * j, 0.0, 0.0);
    s.f_WS[static_cast<std::size_t>(j)] = unirelo::Vec3<double>(0.0, 0.0, 80.0);
  }
  StepResult step;
  step.num_envs = 1;
  step.signals.push_back(&s);
  struct Terms {
    double feas = 0, pot = 0, zeta = 0, n_c = 0;
  };
  auto run = [&](double w_c, double lambda_pot) {
    auto cfg = base();
    cfg.method.w_c = w_c;
    cfg.method.lambda_pot = lambda_pot;
    auto r = make_library_reward(1, cfg);
    const auto names = r->term_names();
    auto col = [&](const char* n) {
      const auto it = std::find(names.begin(), names.end(), n);
      EXPECT_NE(it, names.end()) << n;
      return static_cast<int>(it - names.begin());
    };
    r->evaluate(step);
    s.h = 0.2;  // the second step lifts the pelvis: a change of energy for the potential term
    r->evaluate(step);
    s.h = 0.12;
    return Terms{r->term(0, col("feas")), r->term(0, col("potential")), r->term(0, col("zeta")), r->term(0, col("num_contacts"))};
  };
  const Terms a = run(0.5, 2.0), b = run(0.1, 2.0), c = run(0.5, 4.0);
  EXPECT_EQ(a.n_c, 4.0);
  EXPECT_GT(1.0 - a.zeta, 0.9);  // lying: ζ ≈ 0
  EXPECT_NEAR(a.feas - b.feas, (1.0 - a.zeta) * 0.4 * std::log(5.0), 1e-12);
  EXPECT_NE(a.pot, 0.0);
  EXPECT_NEAR(c.pot, 2.0 * a.pot, 1e-12);
  EXPECT_EQ(c.feas, a.feas);
}

/// One step of the reward stage with one aid's weight set by `set(cfg, w)`: the trained total, the
/// column names, α, and the last column (the aid's, when it is on), after a zero style.
struct AidStep {
  double total = 0, alpha = 0, last = 0;
  std::vector<std::string> names;
};
template <typename Set>
AidStep run_aid(const StepResult& step, Set set, double w) {
  auto cfg = base();
  set(cfg, w);
  auto r = make_library_reward(1, cfg);
  r->evaluate(step);
  const float phi[3] = {0.f, 0.f, 0.f};
  r->apply_style(phi);
  AidStep out;
  out.total = r->total(0);
  out.alpha = r->alpha(0);
  out.names = r->term_names();
  out.last = r->term(0, static_cast<int>(out.names.size()) - 1);
  return out;
}

TEST(LibraryReward, FreeJointPenaltyIsTheWeightedSquareSumOfThePinnedJoints) {
  std::array<double, 29> q{};
  q[26] = 1.19;  // right wrist roll, as the get-up policy holds it
  q[12] = -0.64; // waist yaw
  q[3] = 0.9;    // left knee: not a pinned joint, costs nothing
  unirelo::StepSignals<double> s;
  s.h = 0.78;
  s.num_joints = 29;
  s.q = q.data();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const auto set = [](TrainConfig& c, double w) { c.reward.free_joint_weight = w; };
  const AidStep a0 = run_aid(step, set, 0.0), a1 = run_aid(step, set, 0.2);
  const double off = a0.total, on = a1.total;
  const auto& names_off = a0.names;
  const auto& names_on = a1.names;
  EXPECT_NEAR(off - on, 0.2 * (1.19 * 1.19 + 0.64 * 0.64), 1e-12);  // by hand
  EXPECT_EQ(std::find(names_off.begin(), names_off.end(), "free_joint"), names_off.end());  // off: no column
  ASSERT_EQ(names_on.back(), "free_joint");
  auto cfg = base();
  cfg.reward.free_joint_weight = 0.2;
  auto r = make_library_reward(1, cfg);
  r->evaluate(step);
  const float phi[3] = {0.f, 0.f, 0.f};
  r->apply_style(phi);
  const int last = static_cast<int>(names_on.size()) - 1;
  EXPECT_NEAR(r->term(0, last), -0.2 * (1.19 * 1.19 + 0.64 * 0.64), 1e-12);
  const auto it = std::find(names_on.begin(), names_on.end(), "total");
  EXPECT_EQ(r->term(0, static_cast<int>(it - names_on.begin())), r->total(0));  // the log's total is the trained one
}

/// Upright pelvis (h = 0.78 m, CoM 0.7 m over the origin) on two feet 0.2 m apart, four sole
/// corners each (left foot, corners 0-3, at y = +0.1), no corner in contact yet.
unirelo::StepSignals<double> upright_on_two_feet() {
  unirelo::StepSignals<double> s;
  s.h = 0.78;
  s.p_WC = {0.0, 0.0, 0.7};
  s.num_corners = 8;
  for (int c = 0; c < 8; ++c)
    s.p_WFc[static_cast<std::size_t>(c)] = {(c % 2 ? 0.1 : -0.05), (c < 4 ? 0.1 : -0.1) + (c % 4 < 2 ? 0.03 : -0.03), 0.0};
  return s;
}

TEST(LibraryReward, TheFirstStepOfAnEpisodePaysThePotentialFromItsStartState) {
  // Start crouched (pelvis 0.5 m, 0.2 m under h* = 0.7), the step ends upright: E falls by
  // β_h · 0.2 = 1.0 (every other error is the same in both states).
  auto crouched = upright_on_two_feet();
  crouched.h = 0.5;
  const auto upright = upright_on_two_feet();
  StepResult low, high;
  low.num_envs = high.num_envs = 1;
  low.signals = {&crouched};
  high.signals = {&upright};
  const auto cfg = base();
  auto r = make_library_reward(1, cfg);
  const auto names = r->term_names();
  const auto column = [&](const char* n) {
    const auto it = std::find(names.begin(), names.end(), n);
    EXPECT_NE(it, names.end()) << n;
    return static_cast<int>(it - names.begin());
  };
  const int energy = column("energy"), potential = column("potential");
  r->evaluate(low);
  const double e_low = r->term(0, energy);
  r->evaluate(high);
  const double e_high = r->term(0, energy);
  EXPECT_NEAR(e_low - e_high, 5.0 * 0.2, 1e-12);  // by hand: β_h (h* − h)
  const double lambda = 2.0, gamma = cfg.ppo.gamma;  // TcgParams::lambda_pot, the PPO discount
  // A new episode that starts crouched and rises: λ(E_0 − γE_1), as at every later step.
  r->reset_env(0, low);
  r->evaluate(high);
  EXPECT_NEAR(r->term(0, potential), lambda * (e_low - gamma * e_high), 1e-12);
  // One that starts upright and sinks on its first step pays for it (before, an unknown E_0 made
  // the first step free, and the drop on the second step was all gain).
  r->reset_env(0, high);
  r->evaluate(low);
  EXPECT_NEAR(r->term(0, potential), lambda * (e_high - gamma * e_low), 1e-12);
  EXPECT_LT(r->term(0, potential), -0.9);
  // Over an episode the terms telescope: Σ λ(E_{t−1} − γE_t) = λ(E_0 − γE_T + (1 − γ) Σ_{0<t<T} E_t).
  r->reset_env(0, high);
  double sum = 0;
  const StepResult* path[] = {&low, &high, &low, &low};
  for (const auto* st : path) {
    r->evaluate(*st);
    sum += r->term(0, potential);
  }
  EXPECT_NEAR(sum, lambda * (e_high - gamma * e_low + (1 - gamma) * (e_low + e_high + e_low)), 1e-12);
}

TEST(LibraryReward, FeetAirTimePaysEachTouchdownItsAirTimeOverTheTargetGatedByAlphaAndCommand) {
  // Upright on both feet; the left foot (corners 0-3) lifts for a chosen number of 20 ms steps.
  auto s = upright_on_two_feet();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const float phi[3] = {0.f, 0.f, 0.f};
  // Runs `air_steps` steps with the left foot up, then one touchdown step; returns the touchdown
  // step's gait-aid column, the α of that step and the total minus the same total without the aid.
  auto touchdown = [&](int air_steps, double vx, double weight, RewardStage* keep = nullptr) {
    auto cfg = base();
    cfg.reward.feet_air_time = weight;
    cfg.reward.air_time_target = 0.4;
    auto off_cfg = cfg;
    off_cfg.reward.feet_air_time = 0.0;
    auto owned = make_library_reward(1, cfg, 0.02);
    RewardStage* r = keep ? keep : owned.get();
    auto off = make_library_reward(1, off_cfg, 0.02);
    s.command = {vx, 0.0, 0.0};
    for (int k = 0; k <= air_steps; ++k) {
      const bool up = k < air_steps;
      for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = !(up && c < 4);
      r->evaluate(step);
      off->evaluate(step);
      r->apply_style(phi);
      off->apply_style(phi);
    }
    const auto names = r->term_names();
    const int col = static_cast<int>(std::find(names.begin(), names.end(), "feet_air") - names.begin());
    EXPECT_LT(col, static_cast<int>(names.size()));
    return std::array<double, 3>{r->term(0, col), r->alpha(0), r->total(0) - off->total(0)};
  };
  {  // 25 steps = 0.5 s in the air: pays α (0.5 − 0.4) = 0.1 α, times the weight.
    const auto [pay, alpha, diff] = touchdown(25, 0.3, 2.0);
    ASSERT_GT(alpha, 0.1);  // upright on two feet: the gate is open
    EXPECT_NEAR(pay, 2.0 * alpha * 0.1, 1e-9);
    EXPECT_NEAR(diff, pay, 1e-9);  // the column is what the total gains
  }
  {  // a 0.1 s shuffle costs α (0.1 − 0.4); a 1.2 s flight is paid as 2τ = 0.8 s.
    EXPECT_NEAR(touchdown(5, 0.3, 1.0)[0], touchdown(5, 0.3, 1.0)[1] * -0.3, 1e-9);
    const auto [pay, alpha, diff] = touchdown(60, 0.3, 1.0);
    EXPECT_NEAR(pay, alpha * 0.4, 1e-9);
  }
  {  // no planar command (|u_xy| <= 0.1): nothing, however long the step.
    EXPECT_EQ(touchdown(25, 0.05, 2.0)[0], 0.0);
    EXPECT_EQ(touchdown(25, 0.05, 2.0)[2], 0.0);
  }
  {  // lying (α = 0): the same touchdown pays nothing.
    const double h = s.h, o = s.o;
    s.h = 0.1;
    s.o = 0.0;
    const auto [pay, alpha, diff] = touchdown(25, 0.3, 2.0);
    EXPECT_EQ(alpha, 0.0);
    EXPECT_EQ(pay, 0.0);
    s.h = h;
    s.o = o;
  }
  {  // off: no column at all
    auto cfg = base();
    const auto names = make_library_reward(1, cfg)->term_names();
    EXPECT_EQ(std::find(names.begin(), names.end(), "feet_air"), names.end());
  }
}

TEST(LibraryReward, SingleStancePaysAlphaPerStepOnOneFootUpToTwiceTheAirTarget) {
  auto s = upright_on_two_feet();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  auto cfg = base();
  cfg.reward.single_stance = 0.5;
  cfg.reward.air_time_target = 0.4;  // the lifted foot is paid for up to 0.8 s = 40 steps
  const float phi[3] = {0.f, 0.f, 0.f};
  // Per-step single-stance column over `steps` steps with the left foot up (corners 0-3 off).
  auto run = [&](int steps, double vx, bool lift) {
    auto r = make_library_reward(1, cfg, 0.02);
    const auto names = r->term_names();
    EXPECT_EQ(names.back(), "single_stance");
    EXPECT_EQ(std::find(names.begin(), names.end(), "feet_air"), names.end());  // feet_air_time off: no column
    s.command = {vx, 0.0, 0.0};
    for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = !(lift && c < 4);
    std::vector<std::pair<double, double>> v;  // (column, α)
    for (int k = 0; k < steps; ++k) {
      r->evaluate(step);
      r->apply_style(phi);
      v.emplace_back(r->term(0, static_cast<int>(names.size()) - 1), r->alpha(0));
    }
    return v;
  };
  const auto up = run(45, 0.3, true);
  for (int k = 0; k < 45; ++k) {
    // after k + 1 steps up the foot has been in the air (k + 1) · 0.02 s
    const double expect = (k + 1) * 0.02 <= 0.8 + 1e-9 ? 0.5 * up[static_cast<std::size_t>(k)].second : 0.0;
    EXPECT_NEAR(up[static_cast<std::size_t>(k)].first, expect, 1e-12) << "step " << k;
  }
  ASSERT_GT(up[0].second, 0.1);                     // the gate was open
  EXPECT_EQ(up[44].first, 0.0);                     // a one-legged stand stops paying
  for (const auto& [pay, a] : run(5, 0.3, false)) EXPECT_EQ(pay, 0.0);  // double support
  for (const auto& [pay, a] : run(5, 0.05, true)) EXPECT_EQ(pay, 0.0);  // no command
}

// The clock's contact term by hand: with stance share 0.55 and the right foot half a cycle behind,
// φ = 0.2 puts the left foot in stance (0.2) and the right in swing (0.7); φ = 0.6 the other way.
TEST(LibraryReward, AlphaHoldGatesWithTheLargestAlphaOfTheWindow) {
  // Both feet down (α high), then the left foot alone: the CoM is 0.1 m beside that sole, α drops.
  auto two = upright_on_two_feet(), one = upright_on_two_feet();
  for (int c = 0; c < 8; ++c) {
    two.corner_active[static_cast<std::size_t>(c)] = true;
    one.corner_active[static_cast<std::size_t>(c)] = c < 4;
  }
  two.command = one.command = {0.4, 0.0, 0.0};
  StepResult on_two, on_one;
  on_two.num_envs = on_one.num_envs = 1;
  on_two.signals = {&two};
  on_one.signals = {&one};
  auto cfg = base();
  cfg.reward.task_blend = "retain_rise";
  const float phi[3] = {0.3f, -0.2f, 0.5f};
  auto plain = make_library_reward(1, cfg, 0.02);
  const auto names = plain->term_names();
  const auto column = [&](const char* n) {
    return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const int rise = column("rise"), cmd = column("cmd"), task = column("task"), style = column("style");
  plain->evaluate(on_two);
  plain->apply_style(phi);
  const double a_two = plain->alpha(0), style_two = plain->term(0, style);
  plain->evaluate(on_one);
  plain->apply_style(phi);
  const double a_one = plain->alpha(0), style_one = plain->term(0, style);
  ASSERT_GT(a_two, a_one + 0.1);
  ASSERT_NE(style_two, style_one);  // the gates differ, so the style reward tells which α gated it

  cfg.reward.alpha_hold = 0.1;  // 5 control steps of 20 ms, this one included
  auto r = make_library_reward(1, cfg, 0.02);
  r->evaluate(on_two);
  for (int k = 1; k <= 5; ++k) {  // steps 2-5 still see step 1's α; step 6 does not
    r->evaluate(on_one);
    r->apply_style(phi);
    const double want = k <= 4 ? a_two : a_one;
    EXPECT_EQ(r->alpha(0), want) << "step " << k + 1;
    EXPECT_NEAR(r->term(0, task), r->term(0, rise) + want * r->term(0, cmd), 1e-12);  // R_rise + α R_cmd
    EXPECT_NEAR(r->term(0, style), k <= 4 ? style_two : style_one, 1e-6);
  }
  // A reset forgets the window; a saved state keeps it.
  r->evaluate(on_two);
  r->reset_env(0, on_one);
  r->evaluate(on_one);
  EXPECT_EQ(r->alpha(0), a_one);
  r->evaluate(on_two);
  auto restored = make_library_reward(1, cfg, 0.02);
  restored->load_state(r->save_state());
  restored->evaluate(on_one);
  EXPECT_EQ(restored->alpha(0), a_two);
  // Off (0 s), the state is the one written before the hold existed.
  cfg.reward.alpha_hold = 0.0;
  auto off = make_library_reward(1, cfg, 0.02);
  off->evaluate(on_two);
  EXPECT_EQ(off->save_state().size(), plain->save_state().size());
  off->evaluate(on_one);
  EXPECT_EQ(off->alpha(0), a_one);
}

TEST(LibraryReward, GaitContactPaysEachFootWhoseContactMatchesItsClockPhase) {
  auto s = upright_on_two_feet();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  step.gait_phase = {0.2};
  s.command = {0.4, 0.0, 0.0};
  const float phi[3] = {0.f, 0.f, 0.f};
  auto run = [&](double phase, bool left_down, bool right_down, double w) {
    auto cfg = base();
    cfg.env.gait_clock = true;
    cfg.reward.gait_contact = w;
    auto off_cfg = cfg;
    off_cfg.reward.gait_contact = 0.0;
    auto r = make_library_reward(1, cfg, 0.02);
    auto off = make_library_reward(1, off_cfg, 0.02);
    step.gait_phase = {phase};
    for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = c < 4 ? left_down : right_down;
    for (RewardStage* x : {r.get(), off.get()}) {
      x->evaluate(step);
      x->apply_style(phi);
    }
    const auto names = r->term_names();
    const auto it = std::find(names.begin(), names.end(), "gait_contact");
    EXPECT_NE(it, names.end());
    const auto off_names = off->term_names();
    EXPECT_EQ(std::find(off_names.begin(), off_names.end(), "gait_contact"), off_names.end());
    return std::array<double, 3>{r->term(0, static_cast<int>(it - names.begin())), r->alpha(0), r->total(0) - off->total(0)};
  };
  const auto both = run(0.2, true, true, 0.5);
  ASSERT_GT(both[1], 0.1);                                       // the gate is open
  EXPECT_NEAR(both[0], 0.5 * both[1] * 1.0, 1e-12);             // left matches, right should be up
  EXPECT_NEAR(both[2], both[0], 1e-12);                         // the column is what the total gains
  EXPECT_NEAR(run(0.2, true, false, 0.5)[0], 0.5 * run(0.2, true, false, 0.5)[1] * 2.0, 1e-12);  // a step in phase
  EXPECT_EQ(run(0.2, false, true, 0.5)[0], 0.0);                // both feet out of phase
  EXPECT_NEAR(run(0.6, false, true, 0.5)[0], 0.5 * run(0.6, false, true, 0.5)[1] * 2.0, 1e-12);  // the other half
  EXPECT_NEAR(run(0.54, true, true, 1.0)[0], run(0.54, true, true, 1.0)[1] * 2.0, 1e-12);  // 0.54 and 0.04: both stance
  EXPECT_EQ(run(-1.0, true, false, 0.5)[0], 0.0);               // idle clock (no motion command): nothing
  EXPECT_EQ(run(-1.0, true, false, 0.5)[2], 0.0);
}

// Swing height by hand: a foot off the ground pays (Δh − 0.08)², Δh its height above the lower foot
// along n_W; the same on a 15° slope with the whole robot turned with the terrain.
TEST(LibraryReward, SwingHeightCostsTheSquaredMissOfTheLiftedFootAlongTheNormal) {
  const float phi[3] = {0.f, 0.f, 0.f};
  auto cost = [&](unirelo::StepSignals<double> s, double lift, bool left_down) {
    s.num_sites = 2;
    const Eigen::Vector3d n = s.n_W;
    s.p_WS[0] = Eigen::Vector3d(0.02, 0.1, 0.04) + lift * n;
    s.p_WS[1] = Eigen::Vector3d(0.02, -0.1, 0.04);
    s.command = {0.3, 0.0, 0.0};
    for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = c < 4 ? left_down : true;
    StepResult step;
    step.num_envs = 1;
    step.signals = {&s};
    step.gait_phase = {0.7};
    auto cfg = base();
    cfg.env.gait_clock = true;
    cfg.reward.swing_height = 20.0;
    cfg.reward.swing_target = 0.08;
    auto r = make_library_reward(1, cfg, 0.02);
    r->evaluate(step);
    r->apply_style(phi);
    const auto names = r->term_names();
    EXPECT_EQ(names.back(), "swing_height");
    return std::array<double, 2>{r->term(0, static_cast<int>(names.size()) - 1), r->alpha(0)};
  };
  const auto flat = upright_on_two_feet();
  const auto low = cost(flat, 0.05, false);
  ASSERT_GT(low[1], 0.1);
  EXPECT_NEAR(low[0], -20.0 * low[1] * 0.03 * 0.03, 1e-12);
  const auto high = cost(flat, 0.12, false);
  EXPECT_NEAR(high[0], -20.0 * high[1] * 0.04 * 0.04, 1e-12);
  EXPECT_EQ(cost(flat, 0.05, true)[0], 0.0);  // a foot on the ground pays nothing
  auto slope = flat;
  const double th = 15.0 * M_PI / 180.0;
  slope.n_W = Eigen::Vector3d(-std::sin(th), 0, std::cos(th));
  const auto tilted = cost(slope, 0.05, false);
  ASSERT_GT(tilted[1], 0.1);
  EXPECT_NEAR(tilted[0], -20.0 * tilted[1] * 0.03 * 0.03, 1e-12);
}

// Swing unload by hand: at φ = 0.2 the right foot is in swing (leg phase 0.7), so the cost is its
// share of the two feet's normal load; at φ = 0.54 both legs are in stance and nothing is charged.
TEST(LibraryReward, SwingUnloadCostsTheSwingFootsShareOfTheLoad) {
  const float phi[3] = {0.f, 0.f, 0.f};
  auto cost = [&](double phase, double left_n, double right_n, const Eigen::Vector3d& n_W) {
    auto s = upright_on_two_feet();
    for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = true;
    s.n_W = n_W;
    s.num_sites = 2;
    s.f_WS[0] = left_n * n_W + Eigen::Vector3d(3.0, -2.0, 0.0).cross(n_W);  // tangential parts do not count
    s.f_WS[1] = right_n * n_W;
    s.command = {0.3, 0.0, 0.0};
    StepResult step;
    step.num_envs = 1;
    step.signals = {&s};
    step.gait_phase = {phase};
    auto cfg = base();
    cfg.env.gait_clock = true;
    cfg.reward.swing_unload = 2.0;
    auto r = make_library_reward(1, cfg, 0.02);
    r->evaluate(step);
    r->apply_style(phi);
    const auto names = r->term_names();
    EXPECT_EQ(names.back(), "swing_unload");
    return std::array<double, 2>{r->term(0, static_cast<int>(names.size()) - 1), r->alpha(0)};
  };
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const auto even = cost(0.2, 160.0, 160.0, z);
  ASSERT_GT(even[1], 0.1);
  EXPECT_NEAR(even[0], -2.0 * even[1] * 0.5, 1e-12);              // weight shared evenly
  const auto shifted = cost(0.2, 240.0, 80.0, z);
  EXPECT_NEAR(shifted[0], -2.0 * shifted[1] * 0.25, 1e-12);       // onto the stance (left) foot: cheaper
  EXPECT_NEAR(cost(0.7, 240.0, 80.0, z)[0], -2.0 * cost(0.7, 240.0, 80.0, z)[1] * 0.75, 1e-12);  // left in swing
  EXPECT_EQ(cost(0.54, 240.0, 80.0, z)[0], 0.0);                  // both in stance
  EXPECT_EQ(cost(0.2, 0.0, 0.0, z)[0], 0.0);                      // no load (in the air)
  EXPECT_EQ(cost(-1.0, 240.0, 80.0, z)[0], 0.0);                  // idle clock
  const double th = 10.0 * M_PI / 180.0;                          // along the slope's normal
  const Eigen::Vector3d n(-std::sin(th), 0.0, std::cos(th));
  const auto tilted = cost(0.2, 240.0, 80.0, n);
  EXPECT_NEAR(tilted[0], -2.0 * tilted[1] * 0.25, 1e-12);
}

TEST(LibraryReward, ClockAidsWithoutPhasesAreRefusedByName) {
  auto s = upright_on_two_feet();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};  // no gait_phase: the env has no clock
  auto cfg = base();
  cfg.env.gait_clock = true;
  cfg.reward.gait_contact = 0.5;
  auto r = make_library_reward(1, cfg, 0.02);
  try {
    r->evaluate(step);
    ADD_FAILURE() << "evaluated without phases";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("env.gait_clock"), std::string::npos) << e.what();
  }
}

TEST(LibraryReward, FootSlipCostsAlphaTimesTheSquaredPlanarSpeedOfTheFeetInContact) {
  auto s = upright_on_two_feet();
  for (int c = 0; c < 8; ++c)
    s.corner_active[static_cast<std::size_t>(c)] = c != 1;  // one corner of the left foot off: still in contact
  s.v_WF[0] = {0.3, -0.4, 2.0};  // planar 0.5 m/s (the vertical part costs nothing)
  s.v_WF[1] = {0.1, 0.0, 0.0};
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const float phi[3] = {0.f, 0.f, 0.f};
  auto cost = [&](double w) {
    auto cfg = base();
    cfg.reward.foot_slip = w;
    auto r = make_library_reward(1, cfg, 0.02);
    r->evaluate(step);
    r->apply_style(phi);
    const auto names = r->term_names();
    const auto it = std::find(names.begin(), names.end(), "foot_slip");
    return std::array<double, 3>{it == names.end() ? 0.0 : r->term(0, static_cast<int>(it - names.begin())),
                                 r->alpha(0), r->total(0)};
  };
  const auto on = cost(2.0);
  const auto off = cost(0.0);
  ASSERT_GT(on[1], 0.1);
  EXPECT_NEAR(on[0], -2.0 * on[1] * (0.25 + 0.01), 1e-12);  // by hand: 0.5² + 0.1²
  EXPECT_NEAR(on[2] - off[2], on[0], 1e-12);
  for (int c = 0; c < 4; ++c) s.corner_active[static_cast<std::size_t>(c)] = false;  // left foot up: only the right counts
  EXPECT_NEAR(cost(2.0)[0], -2.0 * cost(2.0)[1] * 0.01, 1e-12);
}

TEST(LibraryReward, UpperPostureCostsAlphaTimesTheSquaredOffsetOfWaistAndArmsFromTheDefault) {
  std::array<double, 29> q{};
  for (int j = 0; j < 29; ++j) q[static_cast<std::size_t>(j)] = g1_common::kDefaultAngles[static_cast<std::size_t>(j)];
  q[3] += 0.9;    // left knee: a leg joint, costs nothing
  q[14] = 0.3;    // waist pitch
  q[16] = 0.8;    // left shoulder roll (the wide arm of run 7c)
  q[25] = -0.5;   // right elbow
  const double sq = 0.3 * 0.3 + 0.8 * 0.8 + 0.5 * 0.5;  // by hand
  EXPECT_NEAR(trainer::upper_posture_sq(q.data(), 29), sq, 1e-15);
  EXPECT_EQ(trainer::upper_posture_sq(q.data(), 12), 0.0);  // not the G1's 29 joints
  EXPECT_EQ(trainer::upper_posture_sq(nullptr, 29), 0.0);
  auto bad = q;
  bad[20] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(trainer::upper_posture_sq(bad.data(), 29), 0.0);
  // Brute force over the motor table: a unit offset on joint j costs 1 exactly when j is waist or arm.
  for (int j = 0; j < 29; ++j) {
    auto one = q;
    for (int k = 0; k < 29; ++k) one[static_cast<std::size_t>(k)] = g1_common::kDefaultAngles[static_cast<std::size_t>(k)];
    one[static_cast<std::size_t>(j)] += 1.0;
    const std::string name = g1_common::kJointNames[static_cast<std::size_t>(j)];
    const bool upper = name.rfind("waist", 0) == 0 || name.find("shoulder") != std::string::npos ||
                       name.find("elbow") != std::string::npos || name.find("wrist") != std::string::npos;
    EXPECT_EQ(trainer::upper_posture_sq(one.data(), 29), upper ? 1.0 : 0.0) << name;
  }
  // In the reward: −w α Σ, α from the pipeline (upright standing start, so α is that of the state).
  auto s = upright_on_two_feet();
  for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = true;  // both feet loaded
  s.num_joints = 29;
  s.q = q.data();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const auto set = [](TrainConfig& c, double w) { c.reward.upper_posture = w; };
  const AidStep off = run_aid(step, set, 0.0), on = run_aid(step, set, 1.5);
  EXPECT_EQ(std::find(off.names.begin(), off.names.end(), "upper_posture"), off.names.end());  // off: no column
  ASSERT_EQ(on.names.back(), "upper_posture");
  EXPECT_EQ(off.alpha, on.alpha);
  ASSERT_GT(on.alpha, 0.5);  // upright over both soles: the gate is open
  EXPECT_NEAR(on.last, -1.5 * on.alpha * sq, 1e-12);
  EXPECT_NEAR(off.total - on.total, 1.5 * on.alpha * sq, 1e-12);
  const double a_on = on.alpha;
  // A lying robot (α = 0 at h = 0.1 m, o = 0: the fall rule) pays nothing for its arms.
  s.h = 0.1;
  auto cfg = base();
  cfg.reward.upper_posture = 1.5;
  auto r = make_library_reward(1, cfg);
  r->evaluate(step);
  EXPECT_LT(r->alpha(0), 0.5 * a_on);  // the gate is lower lying than upright ...
  EXPECT_NEAR(r->term(0, static_cast<int>(r->term_names().size()) - 1), -1.5 * r->alpha(0) * sq, 1e-12);  // ... and scales the cost
}

TEST(LibraryReward, UpperPoseMovesTheTargetOfTheUpperPostureCost) {
  std::array<double, 29> q{};
  for (int j = 0; j < 29; ++j) q[static_cast<std::size_t>(j)] = g1_common::kDefaultAngles[static_cast<std::size_t>(j)];
  trainer::UpperPose walks{};  // the authored walks' arms: shoulder pitch 0.2, roll ±0.2, elbow 1.2
  walks[3] = 0.2;   // left shoulder pitch
  walks[4] = 0.2;   // left shoulder roll
  walks[6] = 1.2;   // left elbow
  walks[10] = 0.2;  // right shoulder pitch
  walks[11] = -0.2; // right shoulder roll
  walks[13] = 1.2;  // right elbow
  // The default pose is 2 × (0.04 + 0.04 + 1.44) = 3.04 rad² from that target, by hand ...
  EXPECT_NEAR(trainer::upper_posture_sq(q.data(), 29, walks), 3.04, 1e-12);
  // ... and the target itself costs 0.
  for (int j = 0; j < 17; ++j) q[static_cast<std::size_t>(12 + j)] = walks[static_cast<std::size_t>(j)];
  EXPECT_EQ(trainer::upper_posture_sq(q.data(), 29, walks), 0.0);
  EXPECT_NEAR(trainer::upper_posture_sq(q.data(), 29), 3.04, 1e-12);  // and is that far from the default
  // Through the config, the stage's column: −w α Σ (q − q̄)², q̄ = reward.upper_pose.
  auto s = upright_on_two_feet();
  for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = true;
  s.num_joints = 29;
  s.q = q.data();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const AidStep held = run_aid(step, [](TrainConfig& c, double w) { c.reward.upper_posture = w; }, 2.0);
  EXPECT_NEAR(held.last, -2.0 * held.alpha * 3.04, 1e-12);  // the default target
  const AidStep walk_target = run_aid(
      step,
      [&](TrainConfig& c, double w) {
        c.reward.upper_posture = w;
        c.reward.upper_pose.assign(walks.begin(), walks.end());
      },
      2.0);
  EXPECT_EQ(walk_target.last, 0.0);
  EXPECT_NEAR(walk_target.total - held.total, 2.0 * held.alpha * 3.04, 1e-12);
}

TEST(LibraryReward, UpperVelocityCostsAlphaTimesTheCappedSquaredJointSpeedOfWaistAndArms) {
  std::array<double, 29> qd{};
  qd[3] = 10.0;   // left knee: a leg joint, costs nothing
  qd[12] = 1.5;   // waist yaw
  qd[18] = -2.0;  // left elbow
  qd[28] = 0.5;   // right wrist yaw
  const double sq = 2.25 + 4.0 + 0.25;  // by hand
  EXPECT_NEAR(trainer::upper_velocity_sq(qd.data(), 29), sq, 1e-15);
  EXPECT_EQ(trainer::upper_velocity_sq(qd.data(), 12), 0.0);
  EXPECT_EQ(trainer::upper_velocity_sq(nullptr, 29), 0.0);
  auto fast = qd;
  fast[20] = 30.0;  // 900 rad²/s² on one wrist: the cap
  EXPECT_EQ(trainer::upper_velocity_sq(fast.data(), 29), trainer::kUpperVelocityCap);
  auto bad = qd;
  bad[14] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(trainer::upper_velocity_sq(bad.data(), 29), 0.0);
  // Brute force: 1 rad/s on joint j costs 1 exactly when j is a waist or arm joint (motor 12–28).
  for (int j = 0; j < 29; ++j) {
    std::array<double, 29> one{};
    one[static_cast<std::size_t>(j)] = 1.0;
    const std::string name = g1_common::kJointNames[static_cast<std::size_t>(j)];
    const bool upper = name.find("hip") == std::string::npos && name.find("knee") == std::string::npos &&
                       name.find("ankle") == std::string::npos;
    EXPECT_EQ(trainer::upper_velocity_sq(one.data(), 29), upper ? 1.0 : 0.0) << name;
  }
  auto s = upright_on_two_feet();
  for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = true;
  std::array<double, 29> q{};
  for (int j = 0; j < 29; ++j) q[static_cast<std::size_t>(j)] = g1_common::kDefaultAngles[static_cast<std::size_t>(j)];
  s.num_joints = 29;
  s.q = q.data();
  s.qd = qd.data();
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const auto set = [](TrainConfig& c, double w) { c.reward.upper_velocity = w; };
  const AidStep off = run_aid(step, set, 0.0), on = run_aid(step, set, 0.02);
  EXPECT_EQ(std::find(off.names.begin(), off.names.end(), "upper_velocity"), off.names.end());
  ASSERT_EQ(on.names.back(), "upper_velocity");
  ASSERT_GT(on.alpha, 0.5);
  EXPECT_NEAR(on.last, -0.02 * on.alpha * sq, 1e-12);
  EXPECT_NEAR(off.total - on.total, 0.02 * on.alpha * sq, 1e-12);
  s.h = 0.1;  // lying: a lower gate, a smaller cost
  const AidStep lying = run_aid(step, set, 0.02);
  EXPECT_LT(lying.alpha, 0.5 * on.alpha);
  EXPECT_NEAR(lying.last, -0.02 * lying.alpha * sq, 1e-12);
}

TEST(LibraryReward, TrackSqCostsAlphaTimesTheSquaredNormalizedTrackingErrorInTheHeadingFrame) {
  auto s = upright_on_two_feet();
  for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = true;
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.R_WB = yaw;                                    // heading 0.6 rad: H is the base frame's yaw
  s.v_WR = yaw * Eigen::Vector3d(0.5, 0.1, 0.3);  // (0.5, 0.1) in H; the vertical part is not tracked
  s.w_WR = Eigen::Vector3d(0.0, 0.0, 0.7);
  s.command = {0.25, 0.0, 0.2};
  // By hand: e = ((0.5 − 0.25)/0.25, 0.1/0.25, (0.7 − 0.2)/1) = (1, 0.4, 0.5).
  const double sq = 1.0 + 0.16 + 0.25;
  EXPECT_NEAR(trainer::tracking_error_sq(s), sq, 1e-12);
  auto fast = s;
  fast.v_WR = yaw * Eigen::Vector3d(3.0, 0.0, 0.0);  // (11)² = 121: capped
  EXPECT_EQ(trainer::tracking_error_sq(fast), trainer::kTrackSqCap);
  auto bad = s;
  bad.w_WR.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(trainer::tracking_error_sq(bad), 0.0);
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  const auto set = [](TrainConfig& c, double w) { c.reward.track_sq = w; };
  const AidStep off = run_aid(step, set, 0.0), on = run_aid(step, set, 0.5);
  EXPECT_EQ(std::find(off.names.begin(), off.names.end(), "track_sq"), off.names.end());
  ASSERT_EQ(on.names.back(), "track_sq");
  ASSERT_GT(on.alpha, 0.5);
  EXPECT_EQ(off.alpha, on.alpha);
  EXPECT_NEAR(on.last, -0.5 * on.alpha * sq, 1e-12);
  EXPECT_NEAR(off.total - on.total, 0.5 * on.alpha * sq, 1e-12);
}

// env.walking_starts: two envs in the same state, one of them set not to walk. Its walking aids'
// columns are 0 and its total is the walking env's total less exactly those columns; every other
// term is the same. set_walking(.., true) gives it them back.
TEST(LibraryReward, AnEpisodeThatDoesNotWalkGetsNoneOfTheWalkingAids) {
  auto s = upright_on_two_feet();
  for (int c = 0; c < 4; ++c) s.corner_active[static_cast<std::size_t>(c)] = true;  // left foot down
  std::array<double, 29> q{}, qd{};
  for (int j = 0; j < 29; ++j) q[static_cast<std::size_t>(j)] = g1_common::kDefaultAngles[static_cast<std::size_t>(j)] + 0.1;
  qd[12] = 1.5;
  qd[3] = 2.0;
  s.num_joints = 29;
  s.q = q.data();
  s.qd = qd.data();
  s.command = {0.5, 0.0, 0.2};
  s.v_WR = Eigen::Vector3d(0.1, 0.05, 0.0);
  s.v_WF[0] = {0.2, 0.0, 0.0};  // the standing foot slides
  StepResult step;
  step.num_envs = 2;
  step.signals.push_back(&s);  // (a braced list of two here trips GCC 12's -Wnonnull)
  step.signals.push_back(&s);
  step.gait_phase = {0.7, 0.7};
  auto cfg = base();
  cfg.env.gait_clock = true;
  cfg.reward.gait_contact = 1.0;
  cfg.reward.swing_unload = 1.0;
  cfg.reward.swing_height = 20.0;
  cfg.reward.gait_joint_ref = 4.0;
  cfg.reward.foot_slip = 0.2;
  cfg.reward.upper_posture = 1.0;
  cfg.reward.track_sq = 0.5;
  cfg.reward.upper_velocity = 0.01;
  cfg.reward.feet_air_time = 1.0;
  cfg.reward.single_stance = 0.5;
  cfg.reward.free_joint_weight = 0.1;  // not a walking aid: both envs pay it
  auto r = make_library_reward(2, cfg, 0.02);
  const float phi[6] = {0.1f, 0.2f, 0.3f, 0.1f, 0.2f, 0.3f};
  const auto names = r->term_names();
  const std::vector<std::string> walking = {"feet_air",      "single_stance",  "foot_slip", "gait_contact",
                                            "swing_height",  "swing_unload",   "gait_joint_ref",
                                            "upper_posture", "track_sq",       "upper_velocity"};
  const auto step_both = [&] {
    r->evaluate(step);
    r->apply_style(phi);
  };
  r->set_walking(1, false);
  step_both();
  double aid_sum = 0;
  int nonzero = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const bool is_walking = std::find(walking.begin(), walking.end(), names[i]) != walking.end();
    const double w = r->term(0, static_cast<int>(i)), f = r->term(1, static_cast<int>(i));
    if (names[i] == "total") continue;
    if (is_walking) {
      EXPECT_EQ(f, 0.0) << names[i];
      aid_sum += w;
      nonzero += w != 0.0;
    } else {
      EXPECT_EQ(f, w) << names[i];
    }
  }
  EXPECT_GE(nonzero, 7);  // the state makes most of the aids pay or cost something
  EXPECT_NEAR(r->total(0) - r->total(1), aid_sum, 1e-12);
  // Back to walking: the same step pays both envs alike (the per-env clocks stepped alike).
  r->set_walking(1, true);
  step_both();
  EXPECT_EQ(r->total(1), r->total(0));
  EXPECT_THROW(r->set_walking(2, true), std::out_of_range);
}

// The walking probe by hand: heading 0.6 rad, the base at (0.5, 0.1) m/s in H under a command of
// (0.3, 0.4): err = ‖(0.2, −0.3)‖, cmd = 0.5, along = (0.15 + 0.04) / 0.5. Standing still gives
// err = cmd (a per-step CTE of 1) and along 0; no planar command or a NaN gives nothing.
TEST(TrackingCost, TheWalkingProbeIsTheErrorTheCommandAndTheSpeedAlongItInTheHeadingFrame) {
  auto s = upright_on_two_feet();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.R_WB = yaw;
  s.v_WR = yaw * Eigen::Vector3d(0.5, 0.1, 0.3);
  s.w_WR = Eigen::Vector3d(0.0, 0.0, 0.7);  // yaw rate: not part of the linear probe
  s.command = {0.3, 0.4, 0.2};
  const WalkProbe p = walk_probe(s);
  EXPECT_NEAR(p.err, std::sqrt(0.04 + 0.09), 1e-12);
  EXPECT_NEAR(p.cmd, 0.5, 1e-12);
  EXPECT_NEAR(p.along, (0.5 * 0.3 + 0.1 * 0.4) / 0.5, 1e-12);
  auto still = s;
  still.v_WR.setZero();
  const WalkProbe q = walk_probe(still);
  EXPECT_NEAR(q.err, q.cmd, 1e-12);
  EXPECT_EQ(q.along, 0.0);
  auto on = s;
  on.v_WR = yaw * Eigen::Vector3d(0.3, 0.4, 0.0);  // exactly on command
  EXPECT_NEAR(walk_probe(on).err, 0.0, 1e-12);
  EXPECT_NEAR(walk_probe(on).along, walk_probe(on).cmd, 1e-12);
  auto turn_only = s;
  turn_only.command = {0.0, 0.0, 0.5};
  EXPECT_EQ(walk_probe(turn_only).cmd, 0.0);
  auto bad = s;
  bad.v_WR.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(walk_probe(bad).cmd, 0.0);
}

TEST(LibraryReward, FeetAirClocksSurviveSaveAndLoadAndResetWithTheEnv) {
  auto s = upright_on_two_feet();
  s.command = {0.4, 0.0, 0.0};
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  auto cfg = base();
  cfg.reward.feet_air_time = 1.0;
  auto a = make_library_reward(1, cfg, 0.02);
  auto set_left = [&](bool down) { for (int c = 0; c < 8; ++c) s.corner_active[static_cast<std::size_t>(c)] = c >= 4 || down; };
  const int col = static_cast<int>(a->term_names().size()) - 1;
  set_left(false);
  for (int k = 0; k < 30; ++k) a->evaluate(step);  // 0.6 s in the air
  auto b = make_library_reward(1, cfg, 0.02);
  b->load_state(a->save_state());
  auto c = make_library_reward(1, cfg, 0.02);
  c->load_state(a->save_state());
  c->reset_env(0, step);  // a reset episode starts with both clocks at 0
  set_left(true);
  a->evaluate(step);
  b->evaluate(step);
  c->evaluate(step);
  const double alpha = a->alpha(0);
  ASSERT_GT(alpha, 0.1);
  EXPECT_NEAR(a->term(0, col), alpha * 0.2, 1e-9);  // 0.6 − 0.4
  EXPECT_EQ(b->term(0, col), a->term(0, col));      // the loaded clock carried on
  EXPECT_EQ(c->term(0, col), 0.0);                  // the reset one had no flight to pay
  // A state from before the gait aid (the potential vector alone) loads with the clocks at 0.
  ByteWriter w;
  w.vec(std::vector<double>{0.0});
  auto d = make_library_reward(1, cfg, 0.02);
  EXPECT_NO_THROW(d->load_state(w.take()));
  ByteWriter bad;
  bad.vec(std::vector<double>{0.0});
  bad.vec(std::vector<double>{0.0, 0.0, 0.0});
  EXPECT_THROW(d->load_state(bad.take()), std::runtime_error);
  EXPECT_THROW((void)make_library_reward(1, cfg, 0.0), std::invalid_argument);
}

TEST(LibraryReward, RiseFormSwitchReachesTheLibrary) {
  // The pelvis lifted upside down (h = 0.45 m, o = -0.5), as the 31 M-step policy does from prone.
  unirelo::StepSignals<double> s;
  s.h = 0.45;
  s.o = -0.5;
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  auto rise_of = [&](const std::string& form) {
    auto cfg = base();
    cfg.reward.rise_form = form;
    auto r = make_library_reward(1, cfg);
    const auto names = r->term_names();
    const auto it = std::find(names.begin(), names.end(), "rise");
    EXPECT_NE(it, names.end());
    r->evaluate(step);
    return r->term(0, static_cast<int>(it - names.begin()));
  };
  EXPECT_NEAR(rise_of("sum"), 4.5 * 0.45 / 0.78 + 1.0 * 0.25, 1e-9);      // Eq. (11) as written
  EXPECT_NEAR(rise_of("product"), 5.5 * (0.45 / 0.78) * 0.25, 1e-9);     // the aid
}

// reward.collision_after_upright waives the collision cost exactly when the library's fall rule
// says fallen: at h = h_fall (0.40 m) and o = o_fall (0.5) the cost is charged, one ulp below either
// it is not; without the option it is charged everywhere.
TEST(LibraryReward, CollisionAfterUprightFollowsTheFallRuleAtItsThresholds) {
  unirelo::StepSignals<double> s;
  s.num_undesired_contacts = 3;
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  auto collision_at = [&](double h, double o, bool after_upright) {
    auto cfg = base();
    cfg.reward.collision_after_upright = after_upright;
    auto r = make_library_reward(1, cfg);
    const auto names = r->term_names();
    const auto it = std::find(names.begin(), names.end(), "reg_collision");
    EXPECT_NE(it, names.end());
    s.h = h;
    s.o = o;
    r->evaluate(step);
    return r->term(0, static_cast<int>(it - names.begin()));
  };
  const double charged = collision_at(0.40, 0.5, false);
  EXPECT_NE(charged, 0.0);
  EXPECT_EQ(collision_at(0.40, 0.5, true), charged);                      // at both thresholds: up
  EXPECT_EQ(collision_at(std::nextafter(0.40, 0.0), 0.5, true), 0.0);      // just below h_fall: fallen
  EXPECT_EQ(collision_at(0.40, std::nextafter(0.5, 0.0), true), 0.0);      // just below o_fall: fallen
  EXPECT_EQ(collision_at(std::nan(""), 1.0, true), 0.0);                   // NaN: fallen
  EXPECT_EQ(collision_at(std::nextafter(0.40, 0.0), 0.5, false), charged); // option off: always charged
}
#endif

// env.standing_share = samples: by hand, p = s L_o / (s L_o + (1 − s) L_s); then a brute-force
// run of the start process (envs that draw a start, live its length, report, draw again) must give
// the standing starts s of the env steps, where the episode share gives them far less.
TEST(StartPolicy, StandingShareOfSamplesDrawsStandingSoThatItsStepsAreThatShare) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  cfg.env.standing_fraction = 0.6;
  cfg.env.standing_share = "samples";
  StartPolicy p(cfg, env);
  EXPECT_DOUBLE_EQ(p.standing_probability(), 0.6);  // no lengths yet: the fraction itself
  EpisodeStart standing, other;
  standing.kind = StartKind::kStanding;
  p.report(standing, false, false, 0.0, 50);
  EXPECT_DOUBLE_EQ(p.standing_probability(), 0.6);  // one kind only
  p.report(other, false, false, 0.0, 500);
  EXPECT_DOUBLE_EQ(p.mean_length_standing(), 50.0);  // the first length is taken as it is
  EXPECT_DOUBLE_EQ(p.mean_length_other(), 500.0);
  EXPECT_NEAR(p.standing_probability(), 0.6 * 500 / (0.6 * 500 + 0.4 * 50), 1e-12);  // 0.9375
  EXPECT_NEAR(p.standing_sample_share(), 0.6, 1e-12);  // 0.9375 · 50 / (0.9375 · 50 + 0.0625 · 500)
  p.report(standing, false, false, 0.0, 150);  // exponential mean: 50 + 0.01 (150 − 50)
  EXPECT_NEAR(p.mean_length_standing(), 51.0, 1e-12);
  // The lengths (and so p) survive a checkpoint; a checkpoint from before them loads as none.
  StartPolicy q(cfg, env);
  q.load(p.save(), "test");
  EXPECT_DOUBLE_EQ(q.standing_probability(), p.standing_probability());
  std::string old = p.save();
  old.resize(old.size() - 2 * sizeof(double));
  StartPolicy o(cfg, env);
  o.load(old, "old");
  EXPECT_DOUBLE_EQ(o.standing_probability(), 0.6);
  std::string bad = p.save();
  const double neg = -1;
  std::memcpy(bad.data() + bad.size() - sizeof(double), &neg, sizeof(double));
  EXPECT_THROW(o.load(bad, "bad"), std::runtime_error);

  // Brute force: 64 envs, standing episodes last 40 steps, the others 400.
  auto steps_share = [&](const std::string& mode) {
    auto c = cfg;
    c.env.standing_share = mode;
    StartPolicy sp(c, env);
    Rng r(3);
    std::vector<EpisodeStart> live(64);
    std::vector<int> left(64);
    auto start = [&](std::size_t e) {
      live[e] = sp.draw(r, r.next());
      left[e] = live[e].kind == StartKind::kStanding ? 40 : 400;
    };
    for (std::size_t e = 0; e < live.size(); ++e) start(e);
    double st = 0, all = 0;
    for (int t = 0; t < 60000; ++t)
      for (std::size_t e = 0; e < live.size(); ++e) {
        if (t >= 20000) {  // after the lengths settled
          all += 1;
          st += live[e].kind == StartKind::kStanding ? 1 : 0;
        }
        if (--left[e] == 0) {
          sp.report(live[e], false, false, 0.0, live[e].kind == StartKind::kStanding ? 40 : 400);
          start(e);
        }
      }
    return st / all;
  };
  EXPECT_NEAR(steps_share("samples"), 0.6, 0.02);
  // The episode share: 0.6 · 40 / (0.6 · 40 + 0.4 · 400) = 0.13 of the steps.
  EXPECT_NEAR(steps_share("episodes"), 0.6 * 40 / (0.6 * 40 + 0.4 * 400), 0.02);
  // Off, or all standing: the fraction as it is.
  cfg.env.standing_fraction = 1.0;
  StartPolicy all(cfg, env);
  all.report(standing, false, false, 0.0, 10);
  all.report(other, false, false, 0.0, 500);
  EXPECT_DOUBLE_EQ(all.standing_probability(), 1.0);
}

// env.walking_starts = standing: the standing starts draw their commands as under "all" (same
// generator stream for them), every other start gets u = 0 and draws no command at all.
TEST(StartPolicy, WalkingStartsStandingGivesOnlyTheStandingStartsACommand) {
  FakeEnv env(2, 3, 1);
  auto cfg = base();
  cfg.env.standing_fraction = 0.5;
  cfg.start.clip_fraction = 0.0;
  cfg.command.zero_fraction = 0.0;
  cfg.command.vx = {0.2, 1.0};  // every drawn command has v_x >= 0.2
  StartPolicy all(cfg, env);
  cfg.env.walking_starts = "standing";
  StartPolicy standing(cfg, env);
  EXPECT_TRUE(all.walks(StartKind::kTemplate));
  EXPECT_TRUE(all.walks(StartKind::kClip));
  EXPECT_TRUE(standing.walks(StartKind::kStanding));
  EXPECT_FALSE(standing.walks(StartKind::kTemplate));
  EXPECT_FALSE(standing.walks(StartKind::kClip));
  EXPECT_FALSE(standing.walks(StartKind::kClipBelow));
  Rng ra(5), rs(5);
  int n_standing = 0, n_fallen = 0;
  for (int k = 0; k < 400; ++k) {
    const auto a = all.draw(ra, ra.next());
    EXPECT_GE(a.request.command[0], 0.2);  // under "all" every start walks
    const auto s = standing.draw(rs, rs.next());
    if (s.kind == StartKind::kStanding) {
      ++n_standing;
      EXPECT_GE(s.request.command[0], 0.2);
      EXPECT_LE(s.request.command[0], 1.0);
    } else {
      ++n_fallen;
      EXPECT_EQ(s.request.command, (std::array<double, 3>{0.0, 0.0, 0.0}));
    }
  }
  EXPECT_GT(n_standing, 100);
  EXPECT_GT(n_fallen, 100);
  // A fallen start skips the command's draws: the two streams part at the first one.
  EXPECT_NE(ra.state(), rs.state());
}

TEST(StartPolicy, TppSuccessRuleDecidesWhatTheSamplerCountsForARiseThatFellAgain) {
  FakeEnv env(2, 3, 1);
  auto p_hat_after = [&](const std::string& rule) {
    auto cfg = base();
    cfg.tpp.success = rule;
    StartPolicy p(cfg, env);
    Rng r(11);
    EpisodeStart s;
    do s = p.draw(r, r.next());
    while (s.kind != StartKind::kTemplate);
    for (int k = 0; k < 50; ++k) p.report(s, /*stood=*/true, /*kept_up=*/false, 1.0, 500);
    return p.sampler().success_probability(s.cell.template_index, s.cell.terrain_index);
  };
  const double stood = p_hat_after("stood"), kept = p_hat_after("kept_up");
  EXPECT_GT(stood, 0.9);  // every episode stood: p̂ → 1
  EXPECT_LT(kept, 0.1);   // none stayed up: p̂ → 0
}

}  // namespace
