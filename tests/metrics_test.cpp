// Tests for unirelo/metrics.hpp: hand-made trajectories with known TTS / TTF / ASM / CTE / RTSR,
// degenerate and NaN input, per-seed summaries and mean ± std against hand computation.
#include "unirelo/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <new>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

// Counts global allocations so tests can assert that hot calls do not allocate.
#include "common/counting_new.hpp"

namespace {

using unirelo::MeanStd;
using unirelo::SeedSummary;
using unirelo::TrackingParams;
using unirelo::TrialResult;
using unirelo::TrialSample;
using unirelo::TrialTracker;
using unirelo::UprightCondition;

template <typename T>
class MetricsTest : public ::testing::Test {};
using MetricsScalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(MetricsTest, MetricsScalars);

template <typename S>
constexpr double metrics_tol() {
  return std::is_same_v<S, float> ? 1e-5 : 1e-12;
}

template <typename S>
TrialSample<S> metrics_lying() {
  TrialSample<S> s;
  s.h = S(0.2);
  s.o = S(0.0);
  s.margin = S(-0.3);
  return s;
}

template <typename S>
TrialSample<S> metrics_upright(double margin, double vx = 0.25, double vy = 0.0, double wz = 0.0) {
  TrialSample<S> s;
  s.h = S(0.72);
  s.o = S(0.97);
  s.margin = S(margin);
  s.v_x = S(vx);
  s.v_y = S(vy);
  s.w_z = S(wz);
  s.command = unirelo::Vec3<S>(S(0.25), S(0), S(0));
  return s;
}

// The two per-step rules at their thresholds: exactly at a threshold passes (≥), one ulp below
// fails, one ulp above passes; NaN is never upright and always a fall; ±inf compare as numbers.
TYPED_TEST(MetricsTest, UprightAndFallRulesAtTheirThresholds) {
  using S = TypeParam;
  const UprightCondition<S> u{};
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  const S up = S(2);  // a value far above every threshold (the other coordinate of each pair)
  auto below = [](S x) { return std::nextafter(x, S(-1)); };
  auto above = [](S x) { return std::nextafter(x, S(2)); };
  // Upright: h ≥ 0.60 ∧ o ≥ 0.85.
  EXPECT_TRUE(u.is_upright(S(0.60), S(0.85)));
  EXPECT_TRUE(u.is_upright(above(S(0.60)), up));
  EXPECT_TRUE(u.is_upright(up, above(S(0.85))));
  EXPECT_FALSE(u.is_upright(below(S(0.60)), up));
  EXPECT_FALSE(u.is_upright(up, below(S(0.85))));
  EXPECT_FALSE(u.is_upright(nan, up));
  EXPECT_FALSE(u.is_upright(up, nan));
  EXPECT_TRUE(u.is_upright(inf, inf));
  EXPECT_FALSE(u.is_upright(-inf, up));
  // Fall: h < 0.40 ∨ o < 0.5.
  EXPECT_FALSE(u.has_fallen(S(0.40), S(0.5)));
  EXPECT_FALSE(u.has_fallen(above(S(0.40)), up));
  EXPECT_FALSE(u.has_fallen(up, above(S(0.5))));
  EXPECT_TRUE(u.has_fallen(below(S(0.40)), up));
  EXPECT_TRUE(u.has_fallen(up, below(S(0.5))));
  EXPECT_TRUE(u.has_fallen(nan, up));
  EXPECT_TRUE(u.has_fallen(up, nan));
  EXPECT_TRUE(u.has_fallen(nan, nan));
  EXPECT_TRUE(u.has_fallen(-inf, up));
  // Between the two height thresholds a robot is neither upright nor fallen (kneeling).
  EXPECT_FALSE(u.is_upright(S(0.5), S(0.9)));
  EXPECT_FALSE(u.has_fallen(S(0.5), S(0.9)));
  // Custom thresholds are honoured (the evaluator's --h-fall / --o-fall).
  UprightCondition<S> c;
  c.h_fall = S(0.2);
  c.o_fall = S(0.1);
  EXPECT_FALSE(c.has_fallen(S(0.3), S(0.2)));
  EXPECT_TRUE(c.has_fallen(below(S(0.2)), S(0.2)));
  // TrialTracker applies the same two rules: a sample exactly at h_fall after standing is no fall,
  // one ulp below it is.
  for (const bool at : {true, false}) {
    UprightCondition<S> hold;
    hold.t_hold = S(0.02);  // one step
    TrialTracker<S> tr(S(0.02), hold);
    TrialSample<S> s = metrics_upright<S>(0.1);
    s.h = S(0.60);
    s.o = S(0.85);  // exactly upright
    tr.step(s);
    EXPECT_TRUE(tr.stood());
    s.h = at ? S(0.40) : below(S(0.40));
    tr.step(s);
    EXPECT_EQ(tr.fell(), !at);
  }
}

TYPED_TEST(MetricsTest, CommandTrackingErrorEq15ByHand) {
  using S = TypeParam;
  TrialSample<S> s = metrics_upright<S>(0, 0.30, 0.1, 0.3);
  // [(0.30−0.25)/0.25, 0.1/0.25, 0.3/1] = [0.2, 0.4, 0.3] → √0.29.
  EXPECT_NEAR(unirelo::command_tracking_error(s, S(0.25), S(1)), std::sqrt(0.29), metrics_tol<S>() * 10);
  s.command = unirelo::Vec3<S>(S(0.3), S(0.1), S(0.3));
  EXPECT_NEAR(unirelo::command_tracking_error(s, S(0.25), S(1)), 0.0, metrics_tol<S>());
  s.w_z = std::numeric_limits<S>::quiet_NaN();
  EXPECT_TRUE(std::isnan(unirelo::command_tracking_error(s, S(0.25), S(1))));
}

TYPED_TEST(MetricsTest, ConstructorValidatesAndConvertsDurations) {
  using S = TypeParam;
  EXPECT_THROW(TrialTracker<S>(S(0)), std::invalid_argument);
  EXPECT_THROW(TrialTracker<S>(S(-0.02)), std::invalid_argument);
  EXPECT_THROW(TrialTracker<S>(std::numeric_limits<S>::quiet_NaN()), std::invalid_argument);
  UprightCondition<S> u;
  u.t_hold = S(-1);
  EXPECT_THROW(TrialTracker<S>(S(0.02), u), std::invalid_argument);
  TrackingParams<S> t;
  t.v_ref = S(0);
  EXPECT_THROW(TrialTracker<S>(S(0.02), {}, t), std::invalid_argument);
  t = {};
  t.eval_duration = S(0);
  EXPECT_THROW(TrialTracker<S>(S(0.02), {}, t), std::invalid_argument);
  // Defaults at 50 Hz: 0.5 s hold = 25 steps, 1 s settle = 50, 4 s window = 200 (no off-by-one
  // from 0.5/0.02 = 25.000000000000004).
  TrialTracker<S> tr(S(0.02));
  EXPECT_EQ(tr.hold_steps(), 25);
  EXPECT_EQ(tr.settle_steps(), 50);
  EXPECT_EQ(tr.eval_steps(), 200);
  u = {};
  u.t_hold = S(0);
  EXPECT_EQ(TrialTracker<S>(S(0.02), u).hold_steps(), 1);  // at least one upright sample
  u.t_hold = S(0.05);
  EXPECT_EQ(TrialTracker<S>(S(0.02), u).hold_steps(), 3);  // 2.5 steps → 3
}

// Small trajectory with every number computable by hand.
TYPED_TEST(MetricsTest, TinyTrajectoryByHand) {
  using S = TypeParam;
  UprightCondition<S> u;
  u.t_hold = S(0.04);  // 2 steps
  TrackingParams<S> t;
  t.settle_delay = S(0);
  t.eval_duration = S(0.04);  // 2 steps
  TrialTracker<S> tr(S(0.02), u, t);
  tr.step(metrics_lying<S>());                  // 1
  tr.step(metrics_upright<S>(0.1));             // 2: hold 1/2, not yet stood → margin not counted
  tr.step(metrics_upright<S>(0.2));             // 3: established → TTS = 0.06, ASM gets 0.2
  tr.step(metrics_upright<S>(0.4, 0.5));        // 4: CTE window, e = |0.25/0.25| = 1
  tr.step(metrics_upright<S>(0.0, 0.25, 0.25, -0.5));  // 5: e = √(1 + 0.25)
  TrialSample<S> fall = metrics_upright<S>(-1.0);
  fall.h = S(0.1);
  tr.step(fall);                                // 6: fall → TTF = (6 − 3)·0.02 = 0.06
  tr.step(metrics_upright<S>(5.0, 9.0));        // 7: ignored (window closed)
  const TrialResult<S> r = tr.result();
  EXPECT_EQ(r.steps, 7);
  EXPECT_TRUE(r.stood);
  EXPECT_NEAR(r.tts, 0.06, metrics_tol<S>());
  EXPECT_NEAR(r.upright_onset, 0.04, metrics_tol<S>());
  EXPECT_TRUE(r.fell);
  EXPECT_NEAR(r.ttf, 0.06, metrics_tol<S>());
  EXPECT_EQ(r.asm_samples, 3);
  EXPECT_NEAR(r.asm_m, (0.2 + 0.4 + 0.0) / 3.0, metrics_tol<S>());
  EXPECT_EQ(r.cte_samples, 2);
  EXPECT_NEAR(r.cte, (1.0 + std::sqrt(1.25)) / 2.0, metrics_tol<S>() * 10);
  EXPECT_TRUE(r.cte_complete);
  EXPECT_FALSE(r.rtsr_success);  // fell within the horizon
}

// The 50 Hz trajectory used below: lying 50 steps, upright 10, one low step (hold broken), then
// upright from step 62, so the 25-step hold completes at step 86 (TTS = 1.72 s, onset 1.24 s).
// After standing: margin 0.01·(k mod 4); tracking error 1 (v_x = 0) outside the command window and
// √0.29 inside it (steps 137..336 = TTS + (50, 250] steps).
template <typename S>
void metrics_feed(TrialTracker<S>& tr, int last_step, int fall_step) {
  for (int k = 1; k <= last_step; ++k) {
    TrialSample<S> s;
    if (k <= 50) {
      s = metrics_lying<S>();
    } else if (k <= 60) {
      s = metrics_upright<S>(0.5);
    } else if (k == 61) {
      s = metrics_upright<S>(0.5);
      s.h = S(0.55);  // below h_min (0.60) but above h_fall: not upright, not a fall
    } else {
      const bool in_window = k >= 137 && k <= 336;
      s = in_window ? metrics_upright<S>(0.01 * (k % 4), 0.30, 0.1, 0.3) : metrics_upright<S>(0.01 * (k % 4), 0.0);
      if (k == fall_step) s.o = S(0.3);
    }
    tr.step(s);
  }
}

template <typename S>
TrialTracker<S> metrics_run(int last_step, int fall_step, S cte_max) {
  TrackingParams<S> t;
  t.cte_max = cte_max;
  TrialTracker<S> tr(S(0.02), {}, t);
  metrics_feed(tr, last_step, fall_step);
  return tr;
}

double metrics_mean_margin(int from, int to) {
  double sum = 0;
  for (int k = from; k <= to; ++k) sum += 0.01 * (k % 4);
  return sum / (to - from + 1);
}

TYPED_TEST(MetricsTest, StoodNeverFellTracksAndSucceeds) {
  using S = TypeParam;
  const TrialResult<S> r = metrics_run<S>(399, -1, S(0.6)).result();
  EXPECT_TRUE(r.stood);
  EXPECT_NEAR(r.tts, 1.72, metrics_tol<S>());
  EXPECT_NEAR(r.upright_onset, 1.24, metrics_tol<S>());
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(std::isnan(r.ttf));
  EXPECT_EQ(r.asm_samples, 399 - 86 + 1);
  EXPECT_NEAR(r.asm_m, metrics_mean_margin(86, 399), metrics_tol<S>());
  EXPECT_EQ(r.cte_samples, 200);
  EXPECT_NEAR(r.cte, std::sqrt(0.29), metrics_tol<S>() * 10);
  EXPECT_TRUE(r.cte_complete);
  EXPECT_TRUE(r.rtsr_success);
  // Same trial with a stricter threshold (√0.29 ≈ 0.539 > 0.5) fails RTSR but keeps its CTE.
  const TrialResult<S> strict = metrics_run<S>(399, -1, S(0.5)).result();
  EXPECT_FALSE(strict.rtsr_success);
  EXPECT_NEAR(strict.cte, r.cte, metrics_tol<S>());
}

TYPED_TEST(MetricsTest, FallAfterWindowStillFailsRtsr) {
  using S = TypeParam;
  const TrialResult<S> r = metrics_run<S>(420, 400, S(0.6)).result();
  EXPECT_TRUE(r.fell);
  EXPECT_NEAR(r.ttf, (400 - 86) * 0.02, metrics_tol<S>() * 10);
  EXPECT_TRUE(r.cte_complete);
  EXPECT_FALSE(r.rtsr_success);
  EXPECT_EQ(r.asm_samples, 400 - 86);  // the fall step itself is excluded
  EXPECT_NEAR(r.asm_m, metrics_mean_margin(86, 399), metrics_tol<S>());
}

TYPED_TEST(MetricsTest, FallInsideWindowGivesPartialCte) {
  using S = TypeParam;
  const TrialResult<S> r = metrics_run<S>(500, 300, S(0.6)).result();
  EXPECT_TRUE(r.fell);
  EXPECT_NEAR(r.ttf, (300 - 86) * 0.02, metrics_tol<S>() * 10);
  EXPECT_FALSE(r.cte_complete);
  EXPECT_EQ(r.cte_samples, 299 - 137 + 1);
  EXPECT_NEAR(r.cte, std::sqrt(0.29), metrics_tol<S>() * 10);
  EXPECT_FALSE(r.rtsr_success);
}

TYPED_TEST(MetricsTest, HorizonEndingBeforeWindowCompletes) {
  using S = TypeParam;
  // Last window step is 336: at 335 the window is incomplete, at 336 complete.
  EXPECT_FALSE(metrics_run<S>(335, -1, S(0.6)).result().cte_complete);
  EXPECT_FALSE(metrics_run<S>(335, -1, S(0.6)).result().rtsr_success);
  EXPECT_TRUE(metrics_run<S>(336, -1, S(0.6)).result().cte_complete);
  EXPECT_TRUE(metrics_run<S>(336, -1, S(0.6)).result().rtsr_success);
  // Before the window starts there is no CTE at all.
  const TrialResult<S> early = metrics_run<S>(136, -1, S(0.6)).result();
  EXPECT_EQ(early.cte_samples, 0);
  EXPECT_TRUE(std::isnan(early.cte));
  // One step before the hold completes: not stood.
  EXPECT_FALSE(metrics_run<S>(85, -1, S(0.6)).result().stood);
  EXPECT_TRUE(metrics_run<S>(86, -1, S(0.6)).result().stood);
}

TYPED_TEST(MetricsTest, NeverStood) {
  using S = TypeParam;
  TrialTracker<S> tr(S(0.02));
  for (int k = 0; k < 600; ++k) {
    TrialSample<S> s = metrics_upright<S>(0.05);
    s.o = S(0.8);  // high but tilted beyond o_min: never upright
    tr.step(s);
  }
  const TrialResult<S> r = tr.result();
  EXPECT_FALSE(r.stood);
  EXPECT_FALSE(r.fell);
  EXPECT_TRUE(std::isnan(r.tts));
  EXPECT_TRUE(std::isnan(r.ttf));
  EXPECT_TRUE(std::isnan(r.asm_m));
  EXPECT_TRUE(std::isnan(r.cte));
  EXPECT_EQ(r.asm_samples, 0);
  EXPECT_FALSE(r.rtsr_success);
  EXPECT_NEAR(r.duration, 12.0, 1e-4);
  // A dip that would be a "fall" does not count before standing.
  TrialTracker<S> tr2(S(0.02));
  tr2.step(metrics_lying<S>());
  EXPECT_FALSE(tr2.result().fell);
}

TYPED_TEST(MetricsTest, NanInputsAreHandledAsDocumented) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  UprightCondition<S> u;
  u.t_hold = S(0.06);  // 3 steps
  TrackingParams<S> t;
  t.settle_delay = S(0);
  t.eval_duration = S(0.06);
  {
    // NaN h breaks the hold.
    TrialTracker<S> tr(S(0.02), u, t);
    tr.step(metrics_upright<S>(0.1));
    tr.step(metrics_upright<S>(0.1));
    TrialSample<S> s = metrics_upright<S>(0.1);
    s.h = nan;
    tr.step(s);
    tr.step(metrics_upright<S>(0.1));
    tr.step(metrics_upright<S>(0.1));
    EXPECT_FALSE(tr.stood());
    tr.step(metrics_upright<S>(0.1));
    EXPECT_TRUE(tr.stood());
    EXPECT_NEAR(tr.result().tts, 0.12, metrics_tol<S>());
    // NaN margin is skipped and counted; NaN velocity in the window is counted and fails RTSR.
    TrialSample<S> m = metrics_upright<S>(0.1);
    m.margin = nan;
    tr.step(m);
    TrialSample<S> v = metrics_upright<S>(0.3);
    v.v_y = nan;
    tr.step(v);
    tr.step(metrics_upright<S>(0.2));
    const TrialResult<S> r = tr.result();
    EXPECT_EQ(r.asm_samples, 3);
    EXPECT_EQ(r.asm_nonfinite, 1);
    EXPECT_NEAR(r.asm_m, 0.2, metrics_tol<S>());
    EXPECT_EQ(r.cte_nonfinite, 1);
    EXPECT_EQ(r.cte_samples, 2);
    EXPECT_TRUE(r.cte_complete);
    EXPECT_NEAR(r.cte, 0.0, metrics_tol<S>());
    EXPECT_FALSE(r.rtsr_success);  // because of the non-finite tracking sample
  }
  {
    // After standing, a NaN o is a fall.
    TrialTracker<S> tr(S(0.02), u, t);
    for (int k = 0; k < 3; ++k) tr.step(metrics_upright<S>(0.1));
    ASSERT_TRUE(tr.stood());
    TrialSample<S> s = metrics_upright<S>(0.1);
    s.o = nan;
    tr.step(s);
    EXPECT_TRUE(tr.fell());
    EXPECT_NEAR(tr.result().ttf, 0.02, metrics_tol<S>());
  }
}

TYPED_TEST(MetricsTest, ResetGivesAFreshTrial) {
  using S = TypeParam;
  TrialTracker<S> tr = metrics_run<S>(420, 400, S(0.6));
  tr.reset();
  EXPECT_EQ(tr.steps(), 0);
  EXPECT_FALSE(tr.stood());
  const TrialResult<S> fresh = TrialTracker<S>(S(0.02)).result();
  const TrialResult<S> r = tr.result();
  EXPECT_EQ(r.stood, fresh.stood);
  EXPECT_EQ(r.asm_samples, 0);
  EXPECT_EQ(r.cte_samples, 0);
  // Replaying a different trial into the reset tracker gives the same numbers as a new tracker.
  metrics_feed(tr, 399, -1);
  const TrialResult<S> a = tr.result(), b = metrics_run<S>(399, -1, S(0.6)).result();
  EXPECT_EQ(a.stood, b.stood);
  EXPECT_FALSE(a.fell);
  EXPECT_EQ(a.tts, b.tts);
  EXPECT_EQ(a.asm_samples, b.asm_samples);
  EXPECT_EQ(a.asm_m, b.asm_m);
  EXPECT_EQ(a.cte_samples, b.cte_samples);
  EXPECT_EQ(a.cte, b.cte);
  EXPECT_EQ(a.rtsr_success, b.rtsr_success);
}

template <typename S>
TrialResult<S> metrics_result(bool stood, double tts, bool fell, double ttf, int asm_n, double asm_m, int cte_n,
                              double cte, bool rtsr) {
  TrialResult<S> r;
  r.stood = stood;
  r.tts = stood ? S(tts) : std::numeric_limits<S>::quiet_NaN();
  r.fell = fell;
  r.ttf = fell ? S(ttf) : std::numeric_limits<S>::quiet_NaN();
  r.asm_samples = asm_n;
  r.asm_m = asm_n > 0 ? S(asm_m) : std::numeric_limits<S>::quiet_NaN();
  r.cte_samples = cte_n;
  r.cte = cte_n > 0 ? S(cte) : std::numeric_limits<S>::quiet_NaN();
  r.rtsr_success = rtsr;
  return r;
}

TYPED_TEST(MetricsTest, SeedSummaryByHand) {
  using S = TypeParam;
  std::vector<TrialResult<S>> seed1{
      metrics_result<S>(true, 2.0, true, 1.0, 10, 0.03, 5, 0.2, false),
      metrics_result<S>(true, 3.0, false, 0, 10, 0.05, 5, 0.4, true),
      metrics_result<S>(false, 0, false, 0, 0, 0, 0, 0, false),
      metrics_result<S>(true, 4.0, true, 3.0, 0, 0, 0, 0, false),
  };
  const SeedSummary<S> s = unirelo::summarize_seed(seed1);
  EXPECT_EQ(s.num_trials, 4);
  EXPECT_EQ(s.num_stood, 3);
  EXPECT_EQ(s.num_fell, 2);
  EXPECT_EQ(s.num_rtsr, 1);
  EXPECT_NEAR(s.sr_percent, 75.0, 1e-5);
  EXPECT_NEAR(s.rtsr_percent, 25.0, 1e-5);
  ASSERT_TRUE(s.tts && s.ttf && s.asm_cm && s.cte);
  EXPECT_NEAR(*s.tts, 3.0, 1e-5);
  EXPECT_NEAR(*s.ttf, 2.0, 1e-5);
  EXPECT_NEAR(*s.asm_cm, 4.0, 1e-5);  // mean(0.03, 0.05) m = 4 cm
  EXPECT_NEAR(*s.cte, 0.3, 1e-5);

  // A seed in which nothing fell has TTF N/A; one where nothing stood has TTS/ASM/CTE N/A.
  std::vector<TrialResult<S>> seed2{metrics_result<S>(true, 2.5, false, 0, 4, 0.02, 4, 0.1, true)};
  const SeedSummary<S> s2 = unirelo::summarize_seed(seed2);
  EXPECT_FALSE(s2.ttf.has_value());
  EXPECT_NEAR(s2.sr_percent, 100.0, 1e-5);
  std::vector<TrialResult<S>> seed3{metrics_result<S>(false, 0, false, 0, 0, 0, 0, 0, false)};
  const SeedSummary<S> s3 = unirelo::summarize_seed(seed3);
  EXPECT_FALSE(s3.tts || s3.ttf || s3.asm_cm || s3.cte);
  EXPECT_EQ(s3.sr_percent, S(0));
  EXPECT_THROW((void)unirelo::summarize_seed(std::vector<TrialResult<S>>{}), std::invalid_argument);

  const auto agg = unirelo::aggregate_seeds(std::vector<SeedSummary<S>>{s, s2, s3});
  EXPECT_EQ(agg.num_seeds, 3);
  // SR over seeds {75, 100, 0}: mean 58.33, sample std = √((16.67² + 41.67² + 58.33²)/2) = 52.04.
  ASSERT_TRUE(agg.sr_percent.mean);
  EXPECT_NEAR(*agg.sr_percent.mean, 175.0 / 3.0, 1e-4);
  EXPECT_NEAR(agg.sr_percent.std, std::sqrt((std::pow(75 - 175.0 / 3, 2) + std::pow(100 - 175.0 / 3, 2) +
                                             std::pow(0 - 175.0 / 3, 2)) / 2.0), 1e-4);
  EXPECT_EQ(agg.ttf.n, 1);  // only seed 1 had falls
  EXPECT_NEAR(*agg.ttf.mean, 2.0, 1e-5);
  EXPECT_EQ(agg.ttf.std, S(0));
  EXPECT_EQ(agg.tts.n, 2);
  EXPECT_NEAR(*agg.tts.mean, 2.75, 1e-5);
  EXPECT_NEAR(agg.tts.std, std::sqrt(2 * 0.25 * 0.25), 1e-5);
  EXPECT_THROW((void)unirelo::aggregate_seeds(std::vector<SeedSummary<S>>{}), std::invalid_argument);
}

TYPED_TEST(MetricsTest, MeanStdAndFormatting) {
  using S = TypeParam;
  const MeanStd<S> m = unirelo::mean_std(std::vector<S>{S(1), S(2), S(3), S(4)});
  ASSERT_TRUE(m.mean);
  EXPECT_NEAR(*m.mean, 2.5, 1e-6);
  EXPECT_NEAR(m.std, std::sqrt(5.0 / 3.0), 1e-6);  // Σ(x−2.5)² = 5, n − 1 = 3
  EXPECT_EQ(m.n, 4);
  EXPECT_EQ(unirelo::format_mean_std(m), "2.50 \xC2\xB1 1.29");
  EXPECT_EQ(unirelo::format_mean_std(m, 3, " +- "), "2.500 +- 1.291");
  EXPECT_EQ(unirelo::format_mean_std(m, 0), "2 \xC2\xB1 1");
  const MeanStd<S> one = unirelo::mean_std(std::vector<S>{S(7.25)});
  EXPECT_EQ(one.std, S(0));
  EXPECT_EQ(unirelo::format_mean_std(one), "7.25 \xC2\xB1 0.00");
  const MeanStd<S> none = unirelo::mean_std(std::vector<std::optional<S>>{std::nullopt, std::nullopt});
  EXPECT_FALSE(none.mean);
  EXPECT_EQ(none.n, 0);
  EXPECT_EQ(unirelo::format_mean_std(none), "N/A");
  EXPECT_EQ(unirelo::format_mean_std(unirelo::mean_std(std::vector<S>{})), "N/A");
  // NaN / inf and nullopt entries are skipped.
  const MeanStd<S> skip = unirelo::mean_std(std::vector<std::optional<S>>{
      S(1), std::numeric_limits<S>::quiet_NaN(), std::nullopt, S(3), std::numeric_limits<S>::infinity()});
  EXPECT_EQ(skip.n, 2);
  EXPECT_NEAR(*skip.mean, 2.0, 1e-6);
  EXPECT_NEAR(skip.std, std::sqrt(2.0), 1e-6);
}

}  // namespace

namespace {

TYPED_TEST(MetricsTest, StepAndResultDoNotAllocate) {
  using S = TypeParam;
  TrialTracker<S> tr(S(0.02));
  const long before = unirelo_test::allocation_count();
  for (int k = 0; k < 1000; ++k) tr.step(k < 10 ? metrics_lying<S>() : metrics_upright<S>(0.02));
  const TrialResult<S> r = tr.result();
  tr.reset();
  EXPECT_EQ(unirelo_test::allocation_count(), before);
  // The counter is live: a real allocation is seen.
  volatile std::size_t n_alloc = 64;
  std::vector<int> probe(n_alloc);
  EXPECT_GT(unirelo_test::allocation_count(), before);
  EXPECT_EQ(probe.size(), std::size_t(64));
  EXPECT_TRUE(r.stood);
}

}  // namespace
