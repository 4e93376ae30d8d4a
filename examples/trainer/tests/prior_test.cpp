// prior_test.cpp — the motion prior's inputs: the AMP normalizer on a joint the reference clips pin
// at one value (the measured cause of the saturated discriminators), the policy side's difference
// velocities, and the logit layer's own weight decay.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "amp.hpp"
#include "trainer/amp_separation.hpp"
#include "test_support.hpp"
#include "trainer/env.hpp"

namespace trainer {
namespace {

constexpr int kD = 6;  // a small AMP frame: [q0, q1, q2, qd0, qd1, qd2]

/// Reference frames: q0 pinned at exactly 0 (as the clips pin the wrists), the rest N(0, 0.3²).
class PinnedReference final : public ReferenceSource {
 public:
  int amp_dim() const override { return kD; }
  void sample(int horizon, int count, std::uint64_t seed, float* out) override {
    Rng r(seed);
    for (int k = 0; k < horizon * count; ++k)
      for (int i = 0; i < kD; ++i) out[k * kD + i] = i == 0 ? 0.f : static_cast<float>(0.3 * rng_normal(r));
  }
};

/// Feeds `steps` policy frames with q0 held at `q0` into `amp` (2 envs) and records them, at α = 0
/// or, with `spread_alpha`, at α cycling through 0, ¼, ½, ¾, 1 so every branch's gate weighs some.
void feed_policy(AmpLearner& amp, float q0, int steps, std::uint64_t seed, bool spread_alpha = false) {
  Rng r(seed);
  std::vector<float> frames(2 * kD);
  StepResult res;
  res.num_envs = 2;
  res.amp_dim = kD;
  res.amp_frames = frames.data();
  for (int t = 0; t < steps; ++t) {
    for (int e = 0; e < 2; ++e)
      for (int i = 0; i < kD; ++i) frames[e * kD + i] = i == 0 ? q0 : static_cast<float>(0.3 * rng_normal(r));
    amp.push_frames(res);
    for (int e = 0; e < 2; ++e) amp.record(e, spread_alpha ? (t % 5) / 4.0 : 0.0);
  }
}

AmpConfig small_amp(const char* norm) {
  AmpConfig c;
  c.disc_hidden = {16};
  c.batch = 64;
  c.updates = 2;
  c.replay_capacity = 256;
  c.norm = norm;
  return c;
}

/// Normalized value of a policy frame with q0 = 1.19 rad (the measured right wrist roll).
float normalized_q0(const AmpLearner& amp) {
  std::vector<float> x(kD, 0.f);
  x[0] = 1.19f;
  amp.normalizer().normalize(x.data(), 1);
  return x[0];
}

TEST(MotionPrior, ReferenceFittedNormalizerClampsAPinnedJointAndTheJointOneDoesNot) {
  PinnedReference refs;
  // Today's normalizer: fitted on reference frames only, σ(q0) = 0, so 1.19 rad maps to
  // 1.19 / 0.01 = 119 units and is clamped to 10: Φ has no slope there (the saturation).
  AmpLearner ref_fit(2, kD, unirelo::GateMode::kContinuous, small_amp("reference"), 10.0);
  ref_fit.fit_normalizer(refs, 1);
  EXPECT_FLOAT_EQ(normalized_q0(ref_fit), static_cast<float>(RunningNorm::kClip));
  // amp.norm = joint: the statistics follow both sides, so the same frame lands well inside ±3 σ.
  AmpLearner joint(2, kD, unirelo::GateMode::kContinuous, small_amp("joint"), 10.0);
  joint.fit_normalizer(refs, 1);
  feed_policy(joint, 1.19f, 64, 2);
  int skipped = 0;
  for (int it = 0; it < 5; ++it) (void)joint.update(refs, 100 + it, skipped);
  EXPECT_EQ(skipped, 0);
  const float z = normalized_q0(joint);
  EXPECT_GT(z, 0.5f);
  EXPECT_LT(z, 3.0f);
  // By hand: the pooled q0 samples are half 0 and (nearly) half 1.19 after the 4096 reference
  // frames of the fit, so μ and σ lie between 0 and 1.19 and σ is far above the 0.01 floor.
  EXPECT_GT(joint.normalizer().mean(0), 0.1);
  EXPECT_LT(joint.normalizer().mean(0), 0.6);
  EXPECT_GT(joint.normalizer().stddev(0), 0.3);
}

TEST(MotionPrior, DifferenceVelocityIsTheBackwardDifferenceOfThePositions) {
  AmpConfig c = small_amp("reference");
  AmpLearner amp(1, kD, unirelo::GateMode::kContinuous, c, 10.0);
  amp.use_difference_velocity(0, 3, 3, 0.02);
  std::vector<float> frame = {0.1f, -0.2f, 0.3f, 9.f, 9.f, 9.f};  // measured q̇ 9 rad/s: jitter
  amp.reset_env(0, frame.data());
  StepResult res;
  res.num_envs = 1;
  res.amp_dim = kD;
  res.amp_frames = frame.data();
  const float slope[3] = {0.5f, -1.0f, 2.0f};  // rad/s
  for (int t = 1; t <= 3; ++t) {
    for (int j = 0; j < 3; ++j) frame[j] = frame[j] + slope[j] * 0.02f;
    amp.push_frames(res);
  }
  const auto hist = amp.window(0);
  ASSERT_EQ(hist.size(), static_cast<std::size_t>(kMaxHorizon) * kD);
  const float* last = hist.data() + static_cast<std::size_t>(kMaxHorizon - 1) * kD;
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(last[3 + j], slope[j], 1e-3) << "joint " << j;
  const float* first = hist.data();  // the reset frame keeps its measured velocity
  EXPECT_EQ(first[3], 9.f);
  EXPECT_THROW(amp.use_difference_velocity(0, 4, 3, 0.02), std::invalid_argument);
  EXPECT_THROW(amp.use_difference_velocity(0, 3, 3, 0.0), std::invalid_argument);
}

TEST(MotionPrior, OutputWeightDecayShrinksOnlyTheLogitLayerFaster) {
  PinnedReference refs;
  auto train = [&](double out_decay) {
    AmpConfig c = small_amp("reference");
    c.weight_decay = 1e-4;
    c.output_weight_decay = out_decay;
    c.disc_lr = 1e-2;
    torch::manual_seed(5);
    AmpLearner amp(2, kD, unirelo::GateMode::kSingle, c, 10.0);
    amp.fit_normalizer(refs, 1);
    feed_policy(amp, 0.5f, 64, 3);
    int skipped = 0;
    for (int it = 0; it < 20; ++it) (void)amp.update(refs, 7 + it, skipped);
    std::vector<float> p;
    amp.append_parameters(p);
    return p;
  };
  const auto plain = train(-1), strong = train(0.5);
  ASSERT_EQ(plain.size(), strong.size());
  // single-scale: one discriminator [6 → 16 → 1]; its logit weights are the 16 values before the
  // final bias
  const std::size_t n = plain.size(), w0 = n - 17;
  double norm_plain = 0, norm_strong = 0;
  for (std::size_t i = w0; i < n - 1; ++i) {
    norm_plain += plain[i] * plain[i];
    norm_strong += strong[i] * strong[i];
  }
  EXPECT_LT(norm_strong, 0.8 * norm_plain);
  // and -1 (the default) is exactly amp.weight_decay for every layer: the same as before the key
  EXPECT_EQ(train(-1), train(1e-4));
}

TEST(MotionPrior, InstanceNoiseChangesTheUpdatesNotTheStyleInputs) {
  PinnedReference refs;
  auto train = [&](double noise) {
    AmpConfig c = small_amp("joint");
    c.input_noise = noise;
    torch::manual_seed(9);
    AmpLearner amp(2, kD, unirelo::GateMode::kSingle, c, 10.0);
    amp.fit_normalizer(refs, 1);
    feed_policy(amp, 0.5f, 64, 3);
    int skipped = 0;
    std::array<double, 3 * kDiscStats> st{};
    for (int it = 0; it < 5; ++it) st = amp.update(refs, 7 + it, skipped);
    EXPECT_EQ(skipped, 0);
    EXPECT_TRUE(std::isfinite(st[1]));
    std::vector<float> p;
    amp.append_parameters(p);
    std::vector<float> phi;
    amp.discriminate(phi);
    return std::make_pair(p, phi);
  };
  const auto clean = train(0.0), noisy = train(0.5), again = train(0.5);
  EXPECT_NE(clean.first, noisy.first);
  EXPECT_EQ(noisy.first, again.first) << "the noise comes from the update's seeded stream";
  EXPECT_EQ(noisy.second, again.second);
}

TEST(MotionPrior, GradientPenaltyOnPolicySamplesFlattensPhiWhereThePolicyIs) {
  // A separable pair: reference q0 pinned at 0, policy q0 at 0.5. With the penalty on reference
  // windows only, Φ may be steep at the policy; with gp_samples = both it is penalized there too.
  // The slope dΦ/dq0 at the policy is measured by central differences through discriminate().
  PinnedReference refs;
  auto slope_at_policy = [&](const char* samples, double* phi_pol) {
    AmpConfig c = small_amp("joint");  // (the reference-fitted normalizer would clamp q0: no slope at all)
    c.gp_samples = samples;
    c.disc_lr = 3e-3;
    torch::manual_seed(21);
    AmpLearner amp(2, kD, unirelo::GateMode::kSingle, c, 10.0);
    amp.fit_normalizer(refs, 1);
    feed_policy(amp, 0.5f, 64, 3);
    int skipped = 0;
    DiscStats st{};
    for (int it = 0; it < 60; ++it) st = amp.update(refs, 100 + it, skipped);
    *phi_pol = st[1];  // mean Φ on the policy windows of the last update
    std::vector<float> frames(2 * kD, 0.f), phi;
    StepResult res;
    res.num_envs = 2;
    res.amp_dim = kD;
    res.amp_frames = frames.data();
    auto phi_at = [&](float q0) {  // a window of identical frames with q0, the rest at 0
      for (int e = 0; e < 2; ++e) frames[static_cast<std::size_t>(e * kD)] = q0;
      for (int k = 0; k < kMaxHorizon; ++k) amp.push_frames(res);
      amp.discriminate(phi);
      return static_cast<double>(phi[0]);  // env 0, branch 0 (single scale)
    };
    const double h = 0.02;
    return std::abs(phi_at(0.5f + static_cast<float>(h)) - phi_at(0.5f - static_cast<float>(h))) / (2 * h);
  };
  double pol_ref = 0, pol_both = 0;
  const double s_ref = slope_at_policy("reference", &pol_ref), s_both = slope_at_policy("both", &pol_both);
  EXPECT_GT(s_ref, 0.0);
  EXPECT_LT(s_both, 0.75 * s_ref) << "slope at the policy: reference-only " << s_ref << ", both " << s_both;
  // ... and Φ on the policy windows sits further from the −1 target (less saturated).
  EXPECT_GT(pol_both, pol_ref) << "mean Φ(pol): reference-only " << pol_ref << ", both " << pol_both;
}
/// kD = 6 features named like the G1's: q.a, q.b, q.c, qd.a, qd.b, qd.c.
struct NamedEnv final : TrainEnv {
  StepResult res;
  int num_envs() const override { return 1; }
  int obs_dim() const override { return 1; }
  int action_dim() const override { return 1; }
  int amp_dim() const override { return kD; }
  int num_templates() const override { return 1; }
  double control_dt() const override { return 0.02; }
  std::string amp_feature_name(int d) const override {
    return std::string(d < 3 ? "q." : "qd.") + static_cast<char>('a' + d % 3);
  }
  const StepResult& reset(int, const ResetRequest&) override { return res; }
  const StepResult& step(const float*, const Wrench*) override { return res; }
  const StepResult& result() const override { return res; }
  long total_blowups() const override { return 0; }
  std::string policy_metadata_json() const override { return "{}"; }
};

TEST(MotionPrior, MaskedJointsResolveByNameAndAnUnknownNameIsRefused) {
  const NamedEnv env;
  EXPECT_EQ(masked_amp_features({"a"}, env), (std::vector<int>{0, 3}));   // a joint: its q and q̇
  EXPECT_EQ(masked_amp_features({"qd.c", "b"}, env), (std::vector<int>{5, 1, 4}));  // one feature, a joint
  try {
    (void)masked_amp_features({"wrist"}, env);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("amp.masked_joints: 'wrist' names no AMP feature"), std::string::npos) << e.what();
  }
}

TEST(MotionPrior, AMaskedFeatureIsZeroOnBothSidesSoNoBranchCanReadIt) {
  // The reference pins q0 at 0 and the policy holds it at 1.19: without the mask q0 separates the
  // sides on its own (TheLearnerReportsTheFeatureTheReferencePinsOnEveryBranch); masked (with its
  // velocity, index 3), both sides read 0 there, the report puts it at AUC ½, and Φ does not
  // depend on it.
  AmpLearner amp(2, kD, unirelo::GateMode::kContinuous, small_amp("joint"), 10.0);
  amp.mask_features({0, 3, 0});
  EXPECT_THROW(amp.mask_features({kD}), std::invalid_argument);
  PinnedReference refs;
  amp.fit_normalizer(refs, 3);
  feed_policy(amp, 1.19f, 100, 4, /*spread_alpha=*/true);
  std::vector<float> frames(2 * kD);
  StepResult res;
  res.num_envs = 2;
  res.amp_dim = kD;
  res.amp_frames = frames.data();
  const auto w = amp.window(0);
  for (int k = 0; k < kMaxHorizon; ++k) {
    EXPECT_EQ(w[static_cast<std::size_t>(k * kD)], 0.f);
    EXPECT_EQ(w[static_cast<std::size_t>(k * kD + 3)], 0.f);
    EXPECT_NE(w[static_cast<std::size_t>(k * kD + 1)], 0.f);
  }
  const auto rep = amp.separation(refs, 5, 256);
  for (const auto& branch : rep)
    for (const auto& f : branch)
      if (f.feature == 0 || f.feature == 3) {
        EXPECT_DOUBLE_EQ(f.auc, 0.5);
        EXPECT_EQ(f.pol_mean, 0.0);
      }
  int skipped = 0;
  (void)amp.update(refs, 6, skipped);
  std::vector<float> phi_a, phi_b;
  for (int e = 0; e < 2; ++e) frames[e * kD] = 0.2f;
  for (int k = 0; k < kMaxHorizon; ++k) amp.push_frames(res);
  amp.discriminate(phi_a);
  for (int e = 0; e < 2; ++e) frames[e * kD] = 5.0f;
  for (int k = 0; k < kMaxHorizon; ++k) amp.push_frames(res);
  amp.discriminate(phi_b);
  EXPECT_EQ(phi_a, phi_b);
}

// ---- which features separate the reference from the policy (amp_separation.hpp) ----

/// P(x_ref > x_pol) + ½ P(x_ref = x_pol) by counting every pair, the policy weighted.
double auc_by_pairs(const std::vector<float>& ref, const std::vector<float>& pol, const std::vector<float>& w) {
  double num = 0, den = 0;
  for (std::size_t j = 0; j < pol.size(); ++j) {
    for (const float r : ref) num += w[j] * (r > pol[j] ? 1.0 : r == pol[j] ? 0.5 : 0.0);
    den += w[j] * static_cast<double>(ref.size());
  }
  return num / den;
}

TEST(AmpSeparation, WeightedAucMatchesCountingEveryPair) {
  Rng r(41);
  for (int trial = 0; trial < 20; ++trial) {
    const int n_ref = 1 + static_cast<int>(rng_below(r, 60)), n_pol = 1 + static_cast<int>(rng_below(r, 60));
    std::vector<float> ref(static_cast<std::size_t>(n_ref)), pol(static_cast<std::size_t>(n_pol)),
        w(static_cast<std::size_t>(n_pol));
    // values on a coarse grid so that ties occur; the policy shifted by a trial-dependent amount
    for (auto& x : ref) x = static_cast<float>(std::round(4 * rng_normal(r)) / 4);
    for (auto& x : pol) x = static_cast<float>(std::round(4 * (rng_normal(r) + 0.1 * (trial - 10))) / 4);
    for (auto& x : w) x = static_cast<float>(rng_uniform(r, 0.0, 2.0));
    w[0] = 0;  // a zero weight counts for nothing
    if (n_pol == 1) w[0] = 1;
    EXPECT_NEAR(weighted_auc(ref.data(), n_ref, 1, pol.data(), w.data(), n_pol, 1), auc_by_pairs(ref, pol, w), 1e-12)
        << "trial " << trial;
  }
}

TEST(AmpSeparation, AucPropertiesSymmetryIdentityShiftAndNoWeight) {
  Rng r(5);
  std::vector<float> a(200), b(150), ones_a(200, 1.f), ones_b(150, 1.f);
  for (auto& x : a) x = static_cast<float>(rng_normal(r));
  for (auto& x : b) x = static_cast<float>(rng_normal(r) + 0.4);
  const double ab = weighted_auc(a.data(), 200, 1, b.data(), ones_b.data(), 150, 1);
  const double ba = weighted_auc(b.data(), 150, 1, a.data(), ones_a.data(), 200, 1);
  EXPECT_NEAR(ab + ba, 1.0, 1e-12);  // swapping the sides mirrors the AUC
  EXPECT_LT(ab, 0.5);                // the policy side (b) is larger
  EXPECT_DOUBLE_EQ(weighted_auc(a.data(), 200, 1, a.data(), ones_a.data(), 200, 1), 0.5);  // the same set
  std::vector<float> far(150);
  for (std::size_t k = 0; k < far.size(); ++k) far[k] = b[k] + 100.f;
  EXPECT_DOUBLE_EQ(weighted_auc(a.data(), 200, 1, far.data(), ones_b.data(), 150, 1), 0.0);  // no overlap
  std::vector<float> zero(150, 0.f);
  EXPECT_TRUE(std::isnan(weighted_auc(a.data(), 200, 1, b.data(), zero.data(), 150, 1)));
  EXPECT_TRUE(std::isnan(weighted_auc(a.data(), 0, 1, b.data(), ones_b.data(), 150, 1)));
  // Strides pick every other value: the same as the packed copy.
  std::vector<float> strided(400);
  for (std::size_t k = 0; k < 200; ++k) strided[2 * k] = a[k];
  EXPECT_DOUBLE_EQ(weighted_auc(strided.data(), 200, 2, b.data(), ones_b.data(), 150, 1), ab);
}

TEST(AmpSeparation, FeatureSeparationRanksThePinnedFeatureFirstOnTheLastFrame) {
  constexpr int H = 3, D = 4, N = 400;
  Rng r(9);
  std::vector<float> ref(static_cast<std::size_t>(N) * H * D), pol(ref.size()), w(N);
  for (int k = 0; k < N; ++k)
    for (int t = 0; t < H; ++t)
      for (int d = 0; d < D; ++d) {
        const std::size_t o = (static_cast<std::size_t>(k) * H + t) * D + d;
        ref[o] = d == 2 ? 0.f : static_cast<float>(rng_normal(r));  // feature 2 pinned at 0 in the reference
        pol[o] = static_cast<float>(rng_normal(r));
        if (d == 2) pol[o] = 1.f + static_cast<float>(0.1 * rng_normal(r));  // ... and held near 1 by the policy
        if (d == 1 && t < H - 1) pol[o] += 50.f;  // differs only before the last frame: not counted
      }
  for (int k = 0; k < N; ++k) w[static_cast<std::size_t>(k)] = k % 2 ? 1.f : 0.f;  // half the windows weigh 0
  const auto s = feature_separation(ref.data(), N, pol.data(), w.data(), N, H, D);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(D));
  EXPECT_EQ(s[0].feature, 2);
  EXPECT_DOUBLE_EQ(s[0].separation(), 1.0);
  EXPECT_DOUBLE_EQ(s[0].ref_mean, 0.0);
  EXPECT_DOUBLE_EQ(s[0].ref_std, 0.0);
  // The policy moments are the weighted ones: the mean over the odd windows' last frame, by hand.
  double m = 0, m2 = 0;
  for (int k = 1; k < N; k += 2) {
    const double x = pol[(static_cast<std::size_t>(k) * H + H - 1) * D + 2];
    m += x / (N / 2);
    m2 += x * x / (N / 2);
  }
  EXPECT_NEAR(s[0].pol_mean, m, 1e-9);
  EXPECT_NEAR(s[0].pol_std, std::sqrt(m2 - m * m), 1e-6);
  for (std::size_t k = 1; k < s.size(); ++k) EXPECT_LT(s[k].separation(), 0.2) << "feature " << s[k].feature;
  for (std::size_t k = 1; k < s.size(); ++k) EXPECT_LE(s[k].separation(), s[k - 1].separation());
  EXPECT_THROW((void)feature_separation(ref.data(), N, pol.data(), w.data(), N, 0, D), std::invalid_argument);
  EXPECT_THROW((void)feature_separation(nullptr, N, pol.data(), w.data(), N, H, D), std::invalid_argument);
}

TEST(AmpSeparation, TheLearnerReportsTheFeatureTheReferencePinsOnEveryBranch) {
  // The reference pins q0 at 0 while the policy holds it at 1.19 rad (the measured wrist roll):
  // the report names q0 first on every branch, with the policy mean at 1.19.
  AmpLearner amp(2, kD, unirelo::GateMode::kContinuous, small_amp("reference"), 10.0);
  PinnedReference refs;
  amp.fit_normalizer(refs, 3);
  feed_policy(amp, 1.19f, 200, 11, /*spread_alpha=*/true);
  const auto rep = amp.separation(refs, 77, 512);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(rep[static_cast<std::size_t>(i)].size(), static_cast<std::size_t>(kD)) << "branch " << i;
    EXPECT_EQ(rep[static_cast<std::size_t>(i)][0].feature, 0) << "branch " << i;
    EXPECT_DOUBLE_EQ(rep[static_cast<std::size_t>(i)][0].separation(), 1.0);
    EXPECT_NEAR(rep[static_cast<std::size_t>(i)][0].pol_mean, 1.19, 1e-5);
  }
  // Its own generator: the same seed gives the same report; the replay is not consumed.
  const auto again = amp.separation(refs, 77, 512);
  EXPECT_EQ(again[1][2].auc, rep[1][2].auc);
}
}  // namespace
}  // namespace trainer
