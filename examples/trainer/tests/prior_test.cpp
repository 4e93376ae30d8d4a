// prior_test.cpp — the motion prior's inputs: the AMP normalizer on a joint the reference clips pin
// at one value (the measured cause of the saturated discriminators), the policy side's difference
// velocities, and the logit layer's own weight decay.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "amp.hpp"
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

/// Feeds `steps` policy frames with q0 held at `q0` into `amp` (2 envs) and records them.
void feed_policy(AmpLearner& amp, float q0, int steps, std::uint64_t seed) {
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
    amp.record(0, 0.0);
    amp.record(1, 0.0);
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

}  // namespace
}  // namespace trainer
