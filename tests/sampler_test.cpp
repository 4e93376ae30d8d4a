// Tests for unirelo/sampler.hpp: Eq. (12) plasticity, Eq. (13) weights and draw frequencies,
// the free functions over plain statistics (by hand, against an independent formula, bit-identical to
// the sampler), sum-tree vs linear scan, determinism, exact save/load, corrupt and hostile input.
#include "unirelo/sampler.hpp"

#include <Eigen/Core>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <limits>
#include <type_traits>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

// Counts global allocations so tests can assert that hot calls do not allocate.
#include "common/counting_new.hpp"

namespace {

using unirelo::ReturnNormalization;
using unirelo::SamplerMode;
using unirelo::TppCell;
using unirelo::TppParams;
using unirelo::TppSampler;
using unirelo::Xoshiro256ss;

template <typename T>
class SamplerTest : public ::testing::Test {};
using SamplerScalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SamplerTest, SamplerScalars);

// Independent reference of Eq. (12): population variance in double, one pass over squares.
template <typename S>
double sampler_ref_variance(const TppSampler<S>& s, int j) {
  double sum = 0, sum_sq = 0;
  for (int xi = 0; xi < s.num_terrains(); ++xi) {
    const double p = s.success_probability(j, xi);
    sum += p;
    sum_sq += p * p;
  }
  const double k = s.num_terrains();
  return sum_sq / k - (sum / k) * (sum / k);
}

// Independent reference of Eq. (13) from the sampler's raw statistics (N, R̄, range), double.
template <typename S>
double sampler_ref_weight(const TppSampler<S>& s, int j, int xi) {
  const auto& p = s.params();
  if (p.mode == SamplerMode::kUniform) return 1.0;
  double v;
  if (s.visits(j, xi) == 0) {
    v = p.value_unvisited;
  } else {
    const double lo = p.normalization == ReturnNormalization::kFixed ? p.return_min : s.return_range_min();
    const double hi = p.normalization == ReturnNormalization::kFixed ? p.return_max : s.return_range_max();
    v = hi > lo ? (s.mean_return(j, xi) - lo) / (hi - lo) : 0.5;
    v = std::min(1.0, std::max(0.0, v));
  }
  const double raw = p.lambda_v * (1.0 - v) + p.lambda_i * sampler_ref_variance(s, j) +
                          p.lambda_u / std::sqrt(static_cast<double>(s.visits(j, xi)) + 1.0);
  return std::max(raw, static_cast<double>(p.floor_weight));
}

// Fills a sampler with varied statistics: template-dependent success rates per terrain.
template <typename S>
void sampler_fill(TppSampler<S>& s, int episodes, std::uint64_t seed) {
  Xoshiro256ss rng(seed);
  for (int e = 0; e < episodes; ++e) {
    const TppCell c = s.sample();
    const double rate = std::fmod(0.13 * c.template_index + 0.31 * c.terrain_index * c.terrain_index, 1.0);
    const bool success = rng.uniform01<double>() < rate;
    const S ret = static_cast<S>(50.0 * rate + 10.0 * rng.uniform01<double>());
    s.update(c, success, ret);
  }
}

// Upper-tail chi-square quantile by the Wilson–Hilferty approximation (accurate to <1% for df ≈ 400).
double sampler_chi2_quantile(int df, double z) {
  const double k = df;
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

template <typename S>
std::vector<double> sampler_ref_probabilities(const TppSampler<S>& s) {
  std::vector<double> w;
  double total = 0;
  for (int j = 0; j < s.num_templates(); ++j)
    for (int xi = 0; xi < s.num_terrains(); ++xi) {
      w.push_back(sampler_ref_weight(s, j, xi));
      total += w.back();
    }
  for (auto& x : w) x /= total;
  return w;
}

double sampler_chi2(const std::vector<long>& counts, const std::vector<double>& prob, long n) {
  double chi2 = 0;
  for (std::size_t c = 0; c < counts.size(); ++c) {
    const double e = static_cast<double>(prob[c]) * static_cast<double>(n);
    const double d = static_cast<double>(counts[c]) - e;
    chi2 += d * d / e;
  }
  return chi2;
}

// ------------------------------------------------------------------------------------------------

TYPED_TEST(SamplerTest, ConstructorRejectsBadSizesAndParams) {
  using S = TypeParam;
  EXPECT_THROW(TppSampler<S>(0, 4), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 0), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(-3, 4), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(1 << 23, 4), std::invalid_argument);
  auto bad = [](auto mutate) {
    TppParams<S> p;
    mutate(p);
    return p;
  };
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.lambda_v = S(-1); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.lambda_i = S(-0.1); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.lambda_u = S(-2); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.lambda_u = std::numeric_limits<S>::quiet_NaN(); })),
               std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.ema_rate = S(0); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.ema_rate = S(1.5); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.floor_weight = S(0); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) { p.p_prior = S(2); })), std::invalid_argument);
  EXPECT_THROW(TppSampler<S>(10, 4, bad([](auto& p) {
                 p.normalization = ReturnNormalization::kFixed;
                 p.return_min = S(5);
                 p.return_max = S(5);
               })),
               std::invalid_argument);
  try {
    TppSampler<S>(10, 4, bad([](auto& p) { p.lambda_v = S(-1); }));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lambda_v"), std::string::npos) << e.what();
  }
  TppSampler<S> ok(3, 4);
  EXPECT_THROW(ok.update({3, 0}, true, S(1)), std::invalid_argument);
  EXPECT_THROW(ok.update({0, 4}, true, S(1)), std::invalid_argument);
  EXPECT_THROW(ok.update({0, 0}, true, std::numeric_limits<S>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(ok.update({0, 0}, true, std::numeric_limits<S>::infinity()), std::invalid_argument);
  EXPECT_THROW((void)ok.weight(-1, 0), std::invalid_argument);
  EXPECT_THROW((void)ok.plasticity(3), std::invalid_argument);
}

TYPED_TEST(SamplerTest, InitialStateIsUniformWithDocumentedValues) {
  using S = TypeParam;
  TppSampler<S> s(7, 4);
  // Unvisited: V̂ = 0, I = 0 (all p̂ = prior), N = 0 → w = λ_v + λ_u = 2.
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(s.plasticity(j), S(0));
    for (int xi = 0; xi < 4; ++xi) {
      EXPECT_EQ(s.weight(j, xi), S(2));
      EXPECT_EQ(s.success_probability(j, xi), S(0.5));
      EXPECT_EQ(s.visits(j, xi), 0);
      EXPECT_NEAR(s.probability(j, xi), S(1) / S(28), S(1e-6));
    }
  }
  EXPECT_EQ(s.total_weight(), S(56));
}

TYPED_TEST(SamplerTest, EmaUpdateMatchesHandComputation) {
  using S = TypeParam;
  TppParams<S> p;
  p.ema_rate = S(0.5);
  TppSampler<S> s(2, 4, p);
  // rate = max(β, 1/N): N=1 → 1, N=2 → 1/2, N=3 → 1/2.
  s.update({1, 2}, true, S(10));
  EXPECT_EQ(s.success_probability(1, 2), S(1));
  EXPECT_EQ(s.mean_return(1, 2), S(10));
  s.update({1, 2}, false, S(20));
  EXPECT_EQ(s.success_probability(1, 2), S(0.5));
  EXPECT_EQ(s.mean_return(1, 2), S(15));
  s.update({1, 2}, false, S(5));
  EXPECT_EQ(s.success_probability(1, 2), S(0.25));
  EXPECT_EQ(s.mean_return(1, 2), S(10));
  EXPECT_EQ(s.visits(1, 2), 3);
  // With the default β = 0.05 the first 20 visits give the exact sample mean.
  TppSampler<S> t(1, 4);
  int succ = 0;
  for (int n = 1; n <= 20; ++n) {
    const bool ok = (n % 3) != 0;
    succ += ok ? 1 : 0;
    t.update({0, 0}, ok, S(n));
    EXPECT_NEAR(t.success_probability(0, 0), S(succ) / S(n), S(1e-5));
    EXPECT_NEAR(t.mean_return(0, 0), S(n + 1) / S(2), S(1e-4));
  }
  // Visit 21 uses β: p ← p + 0.05 (1 − p).
  const S before = t.success_probability(0, 0);
  t.update({0, 0}, true, S(0));
  EXPECT_NEAR(t.success_probability(0, 0), before + S(0.05) * (S(1) - before), S(1e-6));
}

TYPED_TEST(SamplerTest, NormalizedValueRunningAndFixed) {
  using S = TypeParam;
  TppSampler<S> s(2, 4);
  s.update({0, 0}, true, S(10));
  EXPECT_EQ(s.normalized_value(0, 0), S(0.5));  // degenerate range
  EXPECT_EQ(s.normalized_value(0, 1), S(0));    // unvisited → value_unvisited
  s.update({0, 1}, true, S(20));
  EXPECT_EQ(s.normalized_value(0, 0), S(0));
  EXPECT_EQ(s.normalized_value(0, 1), S(1));
  s.update({1, 3}, true, S(12.5));
  EXPECT_NEAR(s.normalized_value(1, 3), S(0.25), S(1e-6));
  EXPECT_EQ(s.return_range_min(), S(10));
  EXPECT_EQ(s.return_range_max(), S(20));

  TppParams<S> p;
  p.normalization = ReturnNormalization::kFixed;
  p.return_min = S(-10);
  p.return_max = S(30);
  TppSampler<S> f(1, 4, p);
  f.update({0, 0}, true, S(0));
  EXPECT_NEAR(f.normalized_value(0, 0), S(0.25), S(1e-6));
  f.update({0, 1}, true, S(100));
  EXPECT_EQ(f.normalized_value(0, 1), S(1));  // clamped
  f.update({0, 2}, true, S(-50));
  EXPECT_EQ(f.normalized_value(0, 2), S(0));  // clamped
}

TYPED_TEST(SamplerTest, PlasticityEqualsBruteForcePopulationVariance) {
  using S = TypeParam;
  TppSampler<S> s(100, 4, {}, 11);
  sampler_fill(s, 20000, 5);
  int nonzero = 0;
  for (int j = 0; j < 100; ++j) {
    const double ref = sampler_ref_variance(s, j);
    EXPECT_NEAR(static_cast<double>(s.plasticity(j)), ref, 1e-5) << "template " << j;
    EXPECT_GE(s.plasticity(j), S(0));
    EXPECT_LE(s.plasticity(j), S(0.25));
    nonzero += ref > 1e-3 ? 1 : 0;
  }
  EXPECT_GT(nonzero, 50);  // the fill makes most templates terrain-sensitive
  // Hand case: p̂ = {1, 0, 0, 0} → mean 1/4, var = (9/16 + 3/16)/4 = 3/16.
  TppSampler<S> h(1, 4);
  h.update({0, 0}, true, S(1));
  h.update({0, 1}, false, S(1));
  h.update({0, 2}, false, S(1));
  h.update({0, 3}, false, S(1));
  EXPECT_NEAR(h.plasticity(0), S(3) / S(16), S(1e-7));
}

TYPED_TEST(SamplerTest, WeightsMatchEquation13) {
  using S = TypeParam;
  for (SamplerMode mode : {SamplerMode::kTpp, SamplerMode::kUniform}) {
    TppParams<S> p;
    p.mode = mode;
    p.lambda_v = S(0.7);
    p.lambda_i = S(3);
    p.lambda_u = S(1.3);
    TppSampler<S> s(50, 4, p, 2);
    sampler_fill(s, 5000, 9);
    double total = 0;
    for (int j = 0; j < 50; ++j)
      for (int xi = 0; xi < 4; ++xi) {
        const double ref = sampler_ref_weight(s, j, xi);
        total += ref;
        EXPECT_NEAR(static_cast<double>(s.weight(j, xi)), ref, 1e-5 * ref) << j << "," << xi;
      }
    EXPECT_NEAR(static_cast<double>(s.total_weight()), total, 1e-5 * total);
  }
}

TYPED_TEST(SamplerTest, FloorKeepsEveryCellAlive) {
  using S = TypeParam;
  TppParams<S> p;
  p.lambda_v = S(0);
  p.lambda_i = S(0);
  p.lambda_u = S(0);
  p.floor_weight = S(0.25);
  TppSampler<S> s(5, 4, p);
  sampler_fill(s, 200, 1);
  for (int j = 0; j < 5; ++j)
    for (int xi = 0; xi < 4; ++xi) EXPECT_EQ(s.weight(j, xi), S(0.25));
  // A solved, non-plastic, well-visited cell with λ_u = 0 would have weight 0 without the floor.
  TppParams<S> q;
  q.lambda_u = S(0);
  q.lambda_i = S(0);
  TppSampler<S> t(1, 4, q);
  t.update({0, 0}, true, S(0));
  t.update({0, 1}, true, S(10));  // V̂(0,1) = 1 → raw weight 0
  EXPECT_EQ(t.weight(0, 1), q.floor_weight);
  EXPECT_GT(t.probability(0, 1), S(0));
}

TYPED_TEST(SamplerTest, UpdateChangesExactlyTheTemplatesWeights) {
  using S = TypeParam;
  TppParams<S> p;
  p.normalization = ReturnNormalization::kFixed;
  p.return_min = S(0);
  p.return_max = S(100);
  TppSampler<S> s(30, 4, p, 4);
  sampler_fill(s, 3000, 8);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<S> before;
    for (int j = 0; j < 30; ++j)
      for (int xi = 0; xi < 4; ++xi) before.push_back(s.weight(j, xi));
    const TppCell c{(trial * 7) % 30, trial % 4};
    const auto n0 = s.visits(c.template_index, c.terrain_index);
    s.update(c, trial % 2 == 0, S(trial * 3));
    EXPECT_EQ(s.visits(c.template_index, c.terrain_index), n0 + 1);
    int changed_other = 0, changed_own = 0;
    for (int j = 0; j < 30; ++j)
      for (int xi = 0; xi < 4; ++xi) {
        const S w = s.weight(j, xi);
        const S w0 = before[static_cast<std::size_t>(j * 4 + xi)];
        if (j != c.template_index) {
          changed_other += (w != w0) ? 1 : 0;
        } else {
          changed_own += (w != w0) ? 1 : 0;
          EXPECT_NEAR(static_cast<double>(w), sampler_ref_weight(s, j, xi), 1e-5);
        }
      }
    EXPECT_EQ(changed_other, 0);
    EXPECT_GE(changed_own, 1);  // at least the visited cell (N changed)
  }
  // Running normalization: widening the range rescales every visited cell.
  TppSampler<S> r(10, 4, {}, 4);
  sampler_fill(r, 500, 8);
  const S w_other = r.weight(9, 3);
  ASSERT_GT(r.visits(9, 3), 0);
  r.update({0, 0}, true, S(1e4));
  EXPECT_NE(r.weight(9, 3), w_other);
  EXPECT_NEAR(static_cast<double>(r.weight(9, 3)), sampler_ref_weight(r, 9, 3), 1e-5);
}

// Weights 1/sqrt(N+1) with N+1 ∈ {1, 4, 16, 64} are dyadic, so every partial sum is exact in float and
// double: the sum tree and a linear cumulative scan must agree on every variate, bit for bit.
TYPED_TEST(SamplerTest, SumTreeMatchesLinearScanExactly) {
  using S = TypeParam;
  TppParams<S> p;
  p.lambda_v = S(0);
  p.lambda_i = S(0);
  p.lambda_u = S(1);
  p.floor_weight = S(1e-3);
  for (int J : {1, 3, 100, 129}) {
    TppSampler<S> s(J, 4, p, 1);
    const int visits[4] = {0, 3, 15, 63};
    for (int j = 0; j < J; ++j)
      for (int xi = 0; xi < 4; ++xi)
        for (int n = 0; n < visits[(j * 5 + xi * 3) % 4]; ++n) s.update({j, xi}, n % 2 == 0, S(1));
    std::vector<S> w;
    for (int j = 0; j < J; ++j)
      for (int xi = 0; xi < 4; ++xi) w.push_back(s.weight(j, xi));
    auto linear = [&](S u) {
      const S target = u * s.total_weight();
      S cum = 0;
      for (std::size_t c = 0; c < w.size(); ++c) {
        cum += w[c];
        if (target < cum) return static_cast<int>(c);
      }
      return static_cast<int>(w.size()) - 1;
    };
    Xoshiro256ss rng(77);
    std::vector<S> us{S(0), S(1) - std::numeric_limits<S>::epsilon() / 2};
    for (int i = 0; i < 20000; ++i) us.push_back(rng.uniform01<S>());
    // Variates landing exactly on cumulative boundaries.
    S cum = 0;
    for (S x : w) {
      cum += x;
      us.push_back(cum / s.total_weight());
    }
    for (S u : us) {
      if (!(u < S(1))) continue;
      const TppCell c = s.sample_at(u);
      ASSERT_EQ(c.template_index * 4 + c.terrain_index, linear(u)) << "J=" << J << " u=" << u;
    }
    // Out-of-range variates are clamped, never leave the cell range.
    for (S u : {S(-1), S(1), S(2), std::numeric_limits<S>::quiet_NaN()}) {
      const TppCell c = s.sample_at(u);
      EXPECT_GE(c.template_index, 0);
      EXPECT_LT(c.template_index, J);
    }
    EXPECT_EQ(s.sample_at(S(1)).template_index, J - 1);
    EXPECT_EQ(s.sample_at(S(0)), (TppCell{0, 0}));
  }
}

// With general (non-dyadic) weights, the chosen cell must bracket the target up to rounding.
TYPED_TEST(SamplerTest, SumTreeBracketsTargetForGeneralWeights) {
  using S = TypeParam;
  TppSampler<S> s(100, 4, {}, 21);
  sampler_fill(s, 10000, 3);
  std::vector<double> cum{0};
  for (int j = 0; j < 100; ++j)
    for (int xi = 0; xi < 4; ++xi) cum.push_back(cum.back() + s.weight(j, xi));
  const double tol = 1e-5 * cum.back();
  Xoshiro256ss rng(5);
  int mismatches = 0;
  for (int i = 0; i < 50000; ++i) {
    const S u = rng.uniform01<S>();
    const TppCell c = s.sample_at(u);
    const auto k = static_cast<std::size_t>(c.template_index * 4 + c.terrain_index);
    const double target = static_cast<double>(u) * cum.back();
    ASSERT_LE(cum[k] - tol, target);
    ASSERT_LT(target, cum[k + 1] + tol);
    mismatches += (cum[k] <= target && target < cum[k + 1]) ? 0 : 1;
  }
  EXPECT_LT(mismatches, 50);
}

TYPED_TEST(SamplerTest, DrawFrequenciesMatchEquation13ChiSquare) {
  using S = TypeParam;
  TppSampler<S> s(100, 4, {}, 1234);
  sampler_fill(s, 30000, 99);
  const auto prob = sampler_ref_probabilities(s);
  // The fill must have produced a clearly non-uniform distribution for the test to mean anything.
  const auto [mn, mx] = std::minmax_element(prob.begin(), prob.end());
  ASSERT_GT(*mx / *mn, 1.5);
  const long n = 200000;
  std::vector<long> counts(prob.size(), 0);
  for (long i = 0; i < n; ++i) {
    const TppCell c = s.sample();
    ++counts[static_cast<std::size_t>(c.template_index * 4 + c.terrain_index)];
  }
  const int df = static_cast<int>(prob.size()) - 1;
  const double threshold = sampler_chi2_quantile(df, 4.753);  // upper-tail p ≈ 1e-6
  const double chi2 = sampler_chi2(counts, prob, n);
  EXPECT_LT(chi2, threshold) << "chi2 = " << chi2 << " df = " << df;
  // Power: the same counts are rejected against deliberately wrong distributions.
  std::vector<double> uniform(prob.size(), 1.0 / static_cast<double>(prob.size()));
  EXPECT_GT(sampler_chi2(counts, uniform, n), threshold);
  std::vector<double> swapped = prob;  // swap terrains 0 and 1 of every template
  for (std::size_t j = 0; j < 100; ++j) std::swap(swapped[j * 4], swapped[j * 4 + 1]);
  EXPECT_GT(sampler_chi2(counts, swapped, n), threshold);
  std::vector<double> tilted = prob;  // 10 % too much mass on the first half of the cells
  double tot = 0;
  for (std::size_t c = 0; c < tilted.size(); ++c) tot += (tilted[c] *= (c < 200 ? 1.1 : 1.0));
  for (auto& x : tilted) x /= tot;
  EXPECT_GT(sampler_chi2(counts, tilted, n), threshold);
}

TYPED_TEST(SamplerTest, UniformModeIsUniform) {
  using S = TypeParam;
  TppParams<S> p;
  p.mode = SamplerMode::kUniform;
  TppSampler<S> s(100, 4, p, 8);
  sampler_fill(s, 5000, 6);
  for (int j = 0; j < 100; ++j)
    for (int xi = 0; xi < 4; ++xi) {
      ASSERT_EQ(s.weight(j, xi), S(1));
      ASSERT_NEAR(s.probability(j, xi), S(1) / S(400), S(1e-7));
    }
  EXPECT_GT(s.plasticity(0) + s.plasticity(1) + s.plasticity(2), S(0));  // statistics still tracked
  const long n = 200000;
  std::vector<long> counts(400, 0), terrain(4, 0);
  for (long i = 0; i < n; ++i) {
    const TppCell c = s.sample();
    ++counts[static_cast<std::size_t>(c.template_index * 4 + c.terrain_index)];
    ++terrain[static_cast<std::size_t>(c.terrain_index)];
  }
  std::vector<double> uni(400, 1.0 / 400);
  const double threshold = sampler_chi2_quantile(399, 4.753);
  EXPECT_LT(sampler_chi2(counts, uni, n), threshold);
  for (long t : terrain) EXPECT_NEAR(static_cast<double>(t) / n, 0.25, 0.01);
}

TYPED_TEST(SamplerTest, SameSeedSameSequenceDifferentSeedDifferent) {
  using S = TypeParam;
  TppSampler<S> a(100, 4, {}, 42), b(100, 4, {}, 42), c(100, 4, {}, 43);
  int differ = 0;
  for (int i = 0; i < 2000; ++i) {
    const TppCell x = a.sample(), y = b.sample(), z = c.sample();
    ASSERT_EQ(x, y) << i;
    differ += (x != z) ? 1 : 0;
    a.update(x, i % 3 == 0, S(i % 11));
    b.update(y, i % 3 == 0, S(i % 11));
    c.update(z, i % 3 == 0, S(i % 11));
  }
  EXPECT_GT(differ, 1900);
  EXPECT_EQ(a.rng(), b.rng());
  EXPECT_NE(a.rng(), c.rng());
}

template <typename S>
std::string sampler_saved(const TppSampler<S>& s) {
  std::ostringstream os;
  s.save(os);
  return os.str();
}

template <typename S>
TppSampler<S> sampler_loaded(const std::string& text) {
  std::istringstream is(text);
  return TppSampler<S>::load(is);
}

TYPED_TEST(SamplerTest, SaveLoadRoundTripIsExact) {
  using S = TypeParam;
  for (auto norm : {ReturnNormalization::kRunningMinMax, ReturnNormalization::kFixed}) {
    TppParams<S> p;
    p.normalization = norm;
    p.return_min = S(-3.3);
    p.return_max = S(61.7);
    p.lambda_i = S(2.9);
    p.ema_rate = S(0.07);
    TppSampler<S> s(100, 4, p, 314);
    sampler_fill(s, 7000, 15);
    const std::string text = sampler_saved(s);
    TppSampler<S> t = sampler_loaded<S>(text);
    EXPECT_EQ(sampler_saved(t), text);  // save ∘ load ∘ save is the identity
    EXPECT_EQ(t.rng(), s.rng());
    for (int j = 0; j < 100; ++j) {
      const S ia = s.plasticity(j), ib = t.plasticity(j);
      ASSERT_EQ(std::memcmp(&ia, &ib, sizeof ia), 0);
      for (int xi = 0; xi < 4; ++xi) {
        const S wa = s.weight(j, xi), wb = t.weight(j, xi);
        ASSERT_EQ(std::memcmp(&wa, &wb, sizeof wa), 0) << j << "," << xi;
        ASSERT_EQ(s.visits(j, xi), t.visits(j, xi));
        const S pa = s.success_probability(j, xi), pb = t.success_probability(j, xi);
        ASSERT_EQ(std::memcmp(&pa, &pb, sizeof pa), 0);
      }
    }
    const S ta = s.total_weight(), tb = t.total_weight();
    EXPECT_EQ(std::memcmp(&ta, &tb, sizeof ta), 0);
    for (int i = 0; i < 3000; ++i) {
      const TppCell x = s.sample(), y = t.sample();
      ASSERT_EQ(x, y) << i;
      s.update(x, i % 4 == 1, S(i % 13) * S(0.7));
      t.update(y, i % 4 == 1, S(i % 13) * S(0.7));
    }
    EXPECT_EQ(sampler_saved(s), sampler_saved(t));
  }
  // A freshly constructed sampler (no range yet) round-trips too.
  TppSampler<S> fresh(3, 4, {}, 5);
  EXPECT_EQ(sampler_saved(sampler_loaded<S>(sampler_saved(fresh))), sampler_saved(fresh));
}

template <typename S>
std::string sampler_load_error(const std::string& text) {
  try {
    (void)sampler_loaded<S>(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "<no error>";
}

std::string sampler_replace_line(const std::string& text, const std::string& key, const std::string& line) {
  const auto pos = text.find("\n" + key + " ");
  if (pos == std::string::npos) return text + "<missing key>";
  const auto end = text.find('\n', pos + 1);
  return text.substr(0, pos + 1) + line + text.substr(end);
}

TYPED_TEST(SamplerTest, CorruptInputGivesClearErrors) {
  using S = TypeParam;
  TppSampler<S> s(3, 4, {}, 9);
  sampler_fill(s, 60, 2);
  const std::string text = sampler_saved(s);
  ASSERT_EQ(sampler_load_error<S>(text), "<no error>");

  // Every truncation fails with a runtime_error.
  for (std::size_t len = 0; len + 1 < text.size(); ++len) {
    const std::string msg = sampler_load_error<S>(text.substr(0, len));
    ASSERT_NE(msg, "<no error>") << "prefix of length " << len << " loaded";
  }
  EXPECT_NE(sampler_load_error<S>(text.substr(0, text.size() / 2)).find("TppSampler::load"), std::string::npos);

  auto expect_error = [&](const std::string& bad, const std::string& needle) {
    const std::string msg = sampler_load_error<S>(bad);
    EXPECT_NE(msg.find(needle), std::string::npos) << "message: " << msg;
  };
  expect_error("", "end of input");
  expect_error("garbage 1\n", "expected field 'unirelo_tpp_sampler', got 'garbage'");
  {
    std::string v2 = text;
    v2.replace(0, std::string("unirelo_tpp_sampler 1").size(), "unirelo_tpp_sampler 2");
    expect_error(v2, "format version: expected 1, got '2'");
  }
  const std::string other = std::is_same_v<S, float> ? "double" : "float";
  expect_error(sampler_replace_line(text, "scalar", "scalar " + other), "scalar type: expected");
  expect_error(sampler_replace_line(text, "cells", "cells 13"), "field 'cells': expected 12");
  expect_error(sampler_replace_line(text, "templates", "templates 4"), "cell");
  expect_error(sampler_replace_line(text, "templates", "templates -1"), "field 'templates'");
  expect_error(sampler_replace_line(text, "terrains", "terrains x"), "field 'terrains'");
  expect_error(sampler_replace_line(text, "rng", "rng 0000000000000000 0000000000000000 0000000000000000 0000000000000000"),
               "all-zero");
  expect_error(sampler_replace_line(text, "rng", "rng 12 34 56 78"), "field 'rng'");
  expect_error(sampler_replace_line(text, "mode", "mode 7"), "field 'mode'");

  const std::string nan_hex = unirelo::detail::tpp_to_hex(std::numeric_limits<S>::quiet_NaN());
  const std::string neg_hex = unirelo::detail::tpp_to_hex(S(-1));
  expect_error(sampler_replace_line(text, "lambda_v", "lambda_v " + neg_hex), "invalid parameters");
  expect_error(sampler_replace_line(text, "lambda_v", "lambda_v " + neg_hex), "lambda_v");
  expect_error(sampler_replace_line(text, "ema_rate", "ema_rate " + nan_hex), "ema_rate");
  expect_error(sampler_replace_line(text, "lambda_i", "lambda_i zz"), "field 'lambda_i'");

  // Cell rows: "j xi N p_hat mean_return".
  const std::string one = unirelo::detail::tpp_to_hex(S(1));
  expect_error(sampler_replace_line(text, "1 2", "1 2 5 " + nan_hex + " " + one), "cell (1,2) p_hat");
  expect_error(sampler_replace_line(text, "1 2", "1 2 5 " + unirelo::detail::tpp_to_hex(S(1.5)) + " " + one),
               "cell (1,2) p_hat");
  expect_error(sampler_replace_line(text, "1 2", "1 2 5 " + one + " " + nan_hex), "cell (1,2) mean_return");
  expect_error(sampler_replace_line(text, "1 2", "1 3 5 " + one + " " + one), "cell (1,2): expected indices 1 2");
  expect_error(sampler_replace_line(text, "1 2", "1 2 -5 " + one + " " + one), "field 'cell.visits'");
  {
    std::string no_end = text.substr(0, text.rfind("end"));
    expect_error(no_end + "fin\n", "expected field 'end', got 'fin'");
  }
}

}  // namespace

namespace {

TYPED_TEST(SamplerTest, DrawsAndUpdatesDoNotAllocate) {
  using S = TypeParam;
  TppSampler<S> s(100, 4, {}, 3);
  sampler_fill(s, 2000, 4);
  s.update({0, 0}, true, S(-1e6));  // widen the range once so the loop below stays inside it
  s.update({0, 1}, true, S(1e6));
  // The free functions over caller buffers do not allocate either.
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  std::vector<S> stats(3 * 400, S(0.5)), out(400);
  const Eigen::Map<const Mat> P(stats.data(), 4, 100), V(stats.data() + 400, 4, 100), N(stats.data() + 800, 4, 100);
  Eigen::Map<Mat> W(out.data(), 4, 100);
  const TppParams<S> params;
  const long before = unirelo_test::allocation_count();
  int acc = 0;
  for (int i = 0; i < 10000; ++i) {
    const TppCell c = s.sample();
    acc += c.template_index;
    s.update(c, i % 2 == 0, S(i % 100));
  }
  S total = S(0);
  for (int i = 0; i < 100; ++i) {
    total += unirelo::tpp_priorities(P, V, N, params, W);
    unirelo::tpp_probabilities(P, V, N, params, W);
  }
  EXPECT_EQ(unirelo_test::allocation_count(), before);
  EXPECT_GT(total, S(0));
  // The counter is live: a real allocation is seen.
  volatile std::size_t n_alloc = 64;
  std::vector<int> probe(n_alloc);
  EXPECT_GT(unirelo_test::allocation_count(), before);
  EXPECT_EQ(probe.size(), std::size_t(64));
  EXPECT_GT(acc, 0);
}

// ---- Eq. (12)-(13) free functions ----------------------------------------------------------------

TYPED_TEST(SamplerTest, PlasticityFunctionByHand) {
  using S = TypeParam;
  using V = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  // {0, 1, 0.5, 0.5}: mean 1/2, deviations ±1/2, 0, 0 → (1/4 + 1/4) / 4 = 1/8.
  V p(4);
  p << S(0), S(1), S(0.5), S(0.5);
  EXPECT_EQ(unirelo::tpp_plasticity(p), S(0.125));
  // Extremes reach the documented maximum 1/4; equal entries give 0; K = 0 gives 0.
  V e(2);
  e << S(0), S(1);
  EXPECT_EQ(unirelo::tpp_plasticity(e), S(0.25));
  EXPECT_EQ(unirelo::tpp_plasticity(V::Constant(5, S(0.3))), S(0));
  EXPECT_EQ(unirelo::tpp_plasticity(V(0)), S(0));
  // {0.2, 0.4, 0.9}: mean 0.5, (0.09 + 0.01 + 0.16) / 3 = 0.26 / 3.
  V q(3);
  q << S(0.2), S(0.4), S(0.9);
  EXPECT_NEAR(static_cast<double>(unirelo::tpp_plasticity(q)), 0.26 / 3, 1e-6);
  V n(2);
  n << S(0.5), std::numeric_limits<S>::quiet_NaN();
  EXPECT_TRUE(std::isnan(unirelo::tpp_plasticity(n)));
}

TYPED_TEST(SamplerTest, PriorityFunctionByHandAndOnHostileInput) {
  using S = TypeParam;
  const TppParams<S> p;  // λ_v = 1, λ_i = 4, λ_u = 1, floor 0.01, value_unvisited 0
  // 1·(1 − 0.25) + 4·0.125 + 1·(3 + 1)^{-1/2} = 0.75 + 0.5 + 0.5.
  EXPECT_EQ(unirelo::tpp_priority(S(0.25), S(0.125), S(3), p), S(1.75));
  // Nothing left to learn: V̂ = 1, I = 0, N → ∞ leaves only the floor.
  const S inf = std::numeric_limits<S>::infinity();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(unirelo::tpp_priority(S(1), S(0), inf, p), p.floor_weight);
  // Clipping: V̂ ∉ [0, 1], I ∉ [0, 1/4], N < 0 read as the nearest valid value.
  EXPECT_EQ(unirelo::tpp_priority(S(-3), S(0), S(0), p), unirelo::tpp_priority(S(0), S(0), S(0), p));
  EXPECT_EQ(unirelo::tpp_priority(S(7), S(9), S(-2), p), unirelo::tpp_priority(S(1), S(0.25), S(0), p));
  // NaN: V̂ → value_unvisited, I → 0, N → 0.
  TppParams<S> q;
  q.value_unvisited = S(0.6);
  EXPECT_EQ(unirelo::tpp_priority(nan, nan, nan, q), unirelo::tpp_priority(S(0.6), S(0), S(0), q));
  // Uniform ablation: 1 for every input.
  q.mode = SamplerMode::kUniform;
  EXPECT_EQ(unirelo::tpp_priority(nan, S(0.2), S(5), q), S(1));
  // Property: finite and within [floor, λ_v + λ_i/4 + λ_u + floor] over a grid of hostile inputs.
  const S vals[] = {-inf, -S(1e30), S(-1), S(0), S(0.1), S(0.25), S(0.5), S(1), S(2), S(1e30), inf, nan};
  const S hi = p.lambda_v + p.lambda_i / S(4) + p.lambda_u + p.floor_weight;
  for (S v : vals)
    for (S i : vals)
      for (S n : vals) {
        const S w = unirelo::tpp_priority(v, i, n, p);
        ASSERT_TRUE(std::isfinite(w) && w >= p.floor_weight && w <= hi) << v << " " << i << " " << n << " → " << w;
      }
}

TYPED_TEST(SamplerTest, NormalizedReturnByHandAndNearOverflow) {
  using S = TypeParam;
  EXPECT_EQ(unirelo::tpp_normalized_return(S(3), S(2), S(6)), S(0.25));
  EXPECT_EQ(unirelo::tpp_normalized_return(S(-10), S(2), S(6)), S(0));
  EXPECT_EQ(unirelo::tpp_normalized_return(S(10), S(2), S(6)), S(1));
  EXPECT_EQ(unirelo::tpp_normalized_return(S(3), S(4), S(4)), S(0.5));   // degenerate range
  EXPECT_EQ(unirelo::tpp_normalized_return(S(3), S(6), S(2)), S(0.5));   // lo > hi
  const S inf = std::numeric_limits<S>::infinity();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(unirelo::tpp_normalized_return(nan, S(0), S(1)), S(0.5));
  EXPECT_EQ(unirelo::tpp_normalized_return(S(0.3), -inf, S(1)), S(0.5));
  EXPECT_EQ(unirelo::tpp_normalized_return(inf, S(0), S(1)), S(1));
  EXPECT_EQ(unirelo::tpp_normalized_return(-inf, S(0), S(1)), S(0));
  // hi − lo overflows: the ratio is still exact where it is representable, by hand.
  const S big = std::numeric_limits<S>::max();
  EXPECT_EQ(unirelo::tpp_normalized_return(S(0), -big, big), S(0.5));
  EXPECT_EQ(unirelo::tpp_normalized_return(big / S(2), -big, big), S(0.75));
  EXPECT_EQ(unirelo::tpp_normalized_return(-big, -big, big), S(0));
  EXPECT_EQ(unirelo::tpp_normalized_return(big, -big, big), S(1));
  // Against long double over a sweep of near-overflow ranges.
  for (int a = 1; a <= 9; ++a)
    for (int b = 1; b <= 9; ++b) {
      const S lo = -(big / S(10)) * S(a), hi = (big / S(10)) * S(b), r = (big / S(20)) * S(b - a);
      const long double ref = (static_cast<long double>(r) - lo) / (static_cast<long double>(hi) - lo);
      ASSERT_NEAR(static_cast<double>(unirelo::tpp_normalized_return(r, lo, hi)), static_cast<double>(ref), 1e-6)
          << a << " " << b;
    }
}

// Independent Eq. (12)-(13) for a K×J table, straight from the paper's formula in double.
inline std::vector<double> sampler_ref_table(const std::vector<double>& p_hat, const std::vector<double>& v_hat,
                                             const std::vector<double>& n, int K, int J, double lv, double li,
                                             double lu, double floor_w) {
  std::vector<double> w(p_hat.size());
  for (int j = 0; j < J; ++j) {
    double sum = 0, sum_sq = 0;
    for (int xi = 0; xi < K; ++xi) {
      sum += p_hat[static_cast<std::size_t>(j * K + xi)];
      sum_sq += p_hat[static_cast<std::size_t>(j * K + xi)] * p_hat[static_cast<std::size_t>(j * K + xi)];
    }
    const double var = sum_sq / K - (sum / K) * (sum / K);
    for (int xi = 0; xi < K; ++xi) {
      const auto c = static_cast<std::size_t>(j * K + xi);
      w[c] = std::max(lv * (1 - v_hat[c]) + li * var + lu * std::pow(n[c] + 1, -0.5), floor_w);
    }
  }
  return w;
}

TYPED_TEST(SamplerTest, TableFunctionsMatchIndependentFormula) {
  using S = TypeParam;
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  constexpr int K = 4, J = 9;
  Xoshiro256ss rng(77);
  std::vector<S> p_hat(K * J), v_hat(K * J);
  std::vector<std::int64_t> visits(K * J);
  std::vector<double> pd(K * J), vd(K * J), nd(K * J);
  for (std::size_t c = 0; c < p_hat.size(); ++c) {
    p_hat[c] = rng.uniform01<S>();
    v_hat[c] = rng.uniform01<S>();
    visits[c] = static_cast<std::int64_t>(rng.next() % 500);
    pd[c] = p_hat[c];
    vd[c] = v_hat[c];
    nd[c] = static_cast<double>(visits[c]);
  }
  TppParams<S> p;
  p.lambda_v = S(0.8);
  p.lambda_i = S(3.5);
  p.lambda_u = S(1.2);
  p.floor_weight = S(0.2);
  const auto ref = sampler_ref_table(pd, vd, nd, K, J, p.lambda_v, p.lambda_i, p.lambda_u, p.floor_weight);
  // Maps over flat [J][K] buffers (cell (j, ξ) at j·K + ξ), int64 counts.
  const Eigen::Map<const Mat> P(p_hat.data(), K, J), V(v_hat.data(), K, J);
  const Eigen::Map<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>> N(visits.data(), K, J);
  Mat w(K, J), prob(K, J);
  const S total = unirelo::tpp_priorities(P, V, N, p, w);
  unirelo::tpp_probabilities(P, V, N, p, prob);
  double ref_total = 0;
  for (double x : ref) ref_total += x;
  EXPECT_NEAR(static_cast<double>(total), ref_total, 1e-5 * ref_total);
  for (int j = 0; j < J; ++j)
    for (int xi = 0; xi < K; ++xi) {
      const double r = ref[static_cast<std::size_t>(j * K + xi)];
      EXPECT_NEAR(static_cast<double>(w(xi, j)), r, 2e-6 * r) << j << "," << xi;
      EXPECT_NEAR(static_cast<double>(prob(xi, j)), r / ref_total, 2e-6) << j << "," << xi;
      EXPECT_GT(prob(xi, j), S(0));
    }
  EXPECT_NEAR(static_cast<double>(prob.sum()), 1.0, 1e-5);
  // Writing into a Map over a caller buffer works the same.
  std::vector<S> out(K * J);
  Eigen::Map<Mat> W(out.data(), K, J);
  EXPECT_EQ(unirelo::tpp_priorities(P, V, N, p, W), total);
  for (int c = 0; c < K * J; ++c) EXPECT_EQ(out[static_cast<std::size_t>(c)], w(c % K, c / K));
  // Boundary checks: shapes, empty table, parameters.
  Mat small(K, J - 1), empty(0, 0);
  EXPECT_THROW(unirelo::tpp_priorities(P, V, N, p, small), std::invalid_argument);
  EXPECT_THROW(unirelo::tpp_priorities(P, V.leftCols(J - 1), N, p, w), std::invalid_argument);
  EXPECT_THROW(unirelo::tpp_priorities(P, V, N.topRows(K - 1), p, w), std::invalid_argument);
  EXPECT_THROW(unirelo::tpp_priorities(empty, empty, empty, p, empty), std::invalid_argument);
  TppParams<S> bad = p;
  bad.lambda_v = S(-1);
  EXPECT_THROW(unirelo::tpp_probabilities(P, V, N, bad, prob), std::invalid_argument);
}

TYPED_TEST(SamplerTest, SamplerWeightsAreTheFreeFunctionsOfItsStatistics) {
  using S = TypeParam;
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  for (auto norm : {ReturnNormalization::kRunningMinMax, ReturnNormalization::kFixed}) {
    TppParams<S> p;
    p.normalization = norm;
    p.return_min = S(5);
    p.return_max = S(40);
    TppSampler<S> s(30, 4, p, 4);
    sampler_fill(s, 3000, 8);
    Mat P(4, 30), V(4, 30), N(4, 30), w(4, 30);
    for (int j = 0; j < 30; ++j)
      for (int xi = 0; xi < 4; ++xi) {
        P(xi, j) = s.success_probability(j, xi);
        V(xi, j) = s.normalized_value(j, xi);
        N(xi, j) = static_cast<S>(s.visits(j, xi));
      }
    (void)unirelo::tpp_priorities(P, V, N, p, w);
    for (int j = 0; j < 30; ++j) {
      ASSERT_EQ(s.plasticity(j), unirelo::tpp_plasticity(P.col(j))) << j;
      for (int xi = 0; xi < 4; ++xi) ASSERT_EQ(s.weight(j, xi), w(xi, j)) << j << "," << xi;  // bit for bit
    }
  }
}

TYPED_TEST(SamplerTest, ParamsThatCouldOverflowTheTotalWeightAreRejected) {
  using S = TypeParam;
  TppParams<S> p;
  p.lambda_u = std::numeric_limits<S>::max() / S(4);
  EXPECT_THROW(TppSampler<S>(2, 4, p), std::invalid_argument);
  p.lambda_u = S(1e20);  // 1e20 · 2^24 ≈ 1.7e27 is finite for float too
  EXPECT_NO_THROW(TppSampler<S>(2, 4, p));
}

// Returns at ±max: R − R̄ overflows. Before the overflow-safe moving average this produced R̄ = ±inf,
// then NaN weights (draws stuck on the last cell) and a state that load() rejected.
TYPED_TEST(SamplerTest, HugeReturnsKeepWeightsFiniteAndTheStateReloadable) {
  using S = TypeParam;
  const S big = std::numeric_limits<S>::max();
  for (auto norm : {ReturnNormalization::kRunningMinMax, ReturnNormalization::kFixed}) {
    TppParams<S> p;
    p.normalization = norm;
    TppSampler<S> s(6, 4, p, 21);
    const S hostile[] = {big, -big, S(0.9) * big, -big, big, S(1), -S(0.5) * big};
    int k = 0;
    for (int round = 0; round < 40; ++round)
      for (int j = 0; j < 6; ++j)
        for (int xi = 0; xi < 4; ++xi) s.update(TppCell{j, xi}, (round + j) % 3 == 0, hostile[k++ % 7]);
    double total = 0;
    for (int j = 0; j < 6; ++j)
      for (int xi = 0; xi < 4; ++xi) {
        ASSERT_TRUE(std::isfinite(s.mean_return(j, xi))) << j << "," << xi;
        const S v = s.normalized_value(j, xi);
        ASSERT_TRUE(v >= S(0) && v <= S(1)) << v;
        const S w = s.weight(j, xi);
        ASSERT_TRUE(std::isfinite(w) && w >= p.floor_weight) << w;
        total += static_cast<double>(s.probability(j, xi));
      }
    EXPECT_NEAR(total, 1.0, 1e-5);
    EXPECT_TRUE(std::isfinite(s.total_weight()));
    // Draws reach every cell (24 cells, weights within a factor ~600 of each other).
    std::vector<int> hits(24, 0);
    for (int i = 0; i < 40000; ++i) {
      const TppCell c = s.sample();
      ++hits[static_cast<std::size_t>(c.template_index * 4 + c.terrain_index)];
    }
    for (int c = 0; c < 24; ++c) EXPECT_GT(hits[static_cast<std::size_t>(c)], 0) << "cell " << c;
    // The state reloads and continues identically.
    std::ostringstream os;
    s.save(os);
    std::istringstream is(os.str());
    TppSampler<S> t = TppSampler<S>::load(is);
    for (int i = 0; i < 200; ++i) ASSERT_EQ(s.sample(), t.sample()) << i;
  }
}

}  // namespace
