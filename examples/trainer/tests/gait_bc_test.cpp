// gait_bc_test.cpp — ppo.gait_bc, the swing reference as a term of the PPO loss: with the
// surrogate silenced (zero advantages) it is the only force on the actor, it pulls the 12 leg
// means onto the stored targets, and with the weight at 0 the actor does not move at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppo.hpp"
#include "trainer/rl_core.hpp"

namespace trainer {
namespace {

constexpr int kObs = 6, kAct = 14, kSteps = 8, kEnvs = 16;

/// Random inputs, a reference target per sample that is a fixed linear map of the inputs (so a
/// network can fit it), and advantages of exactly 0: the clipped surrogate has no gradient.
RolloutStorage silent_rollout() {
  RolloutStorage st(kSteps, kEnvs, kObs, 0, kAct);
  st.enable_reference();
  Rng r(3);
  for (auto& x : st.actor_obs) x = static_cast<float>(rng_normal(r));
  for (auto& x : st.actions) x = static_cast<float>(0.3 * rng_normal(r));
  for (auto& x : st.log_probs) x = -5.f;
  for (auto& x : st.values) x = static_cast<float>(rng_normal(r));
  st.compute_returns(std::vector<float>(kEnvs, 0.f), 0.99, 0.95);
  for (auto& a : st.advantages) a = 0.f;
  for (std::size_t s = 0; s < st.samples(); ++s)
    for (int j = 0; j < RolloutStorage::kReferenceDims; ++j)
      st.reference[s * RolloutStorage::kReferenceDims + j] =
          0.5f * st.actor_obs[s * kObs + static_cast<std::size_t>(j % kObs)] * (j < kObs ? 1.f : -1.f);
  return st;
}

std::vector<float> flat_actor(ActorCritic ac) {
  std::vector<float> v;
  for (const auto& p : ac->actor->parameters()) {
    auto c = p.detach().contiguous();
    v.insert(v.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
  return v;
}

/// Mean over samples and the 12 leg dimensions of (μ − target)², by hand from the actor's output.
double reference_error(ActorCritic ac, const RolloutStorage& st) {
  torch::NoGradGuard ng;
  auto obs = torch::from_blob(const_cast<float*>(st.actor_obs.data()), {static_cast<long>(st.samples()), kObs}, torch::kFloat32);
  auto mu = ac->actor->forward(obs).contiguous();
  const float* m = mu.data_ptr<float>();
  double sum = 0;
  for (std::size_t s = 0; s < st.samples(); ++s)
    for (int j = 0; j < RolloutStorage::kReferenceDims; ++j) {
      const double e = m[s * kAct + static_cast<std::size_t>(j)] - st.reference[s * RolloutStorage::kReferenceDims + j];
      sum += e * e;
    }
  return sum / (static_cast<double>(st.samples()) * RolloutStorage::kReferenceDims);
}

ActorCritic small_net() {
  PolicyConfig pc;
  pc.actor_hidden = {32};
  pc.critic_hidden = {8};
  torch::manual_seed(5);
  return ActorCritic(kObs, kObs, kAct, pc);
}

TEST(GaitBc, TheTermPullsTheLegMeansOntoTheReferenceAndIsTheOnlyForceWhenAdvantagesAreZero) {
  const RolloutStorage st = silent_rollout();
  PpoConfig cfg;
  cfg.epochs = 4;
  cfg.minibatches = 2;
  cfg.minibatch_parts = 1;
  cfg.lr = 3e-3;
  // Off: the surrogate is 0 and the value loss reaches only the critic, so the actor stays put.
  {
    auto ac = small_net();
    const auto before = flat_actor(ac);
    PpoUpdate ppo(ac, cfg);
    Rng rng(1);
    (void)ppo.update(st, rng);
    EXPECT_EQ(flat_actor(ac), before);
  }
  // On: the error to the targets falls to a small share of where it started.
  auto ac = small_net();
  cfg.gait_bc = 1.0;
  PpoUpdate ppo(ac, cfg);
  const double e0 = reference_error(ac, st);
  ASSERT_GT(e0, 0.05);
  Rng rng(1);
  double last = e0;
  for (int k = 0; k < 60; ++k) {
    (void)ppo.update(st, rng);
    if (k == 0) {
      EXPECT_LT(reference_error(ac, st), e0);  // the first update already moves toward the targets
    }
    last = reference_error(ac, st);
  }
  EXPECT_LT(last, 0.1 * e0) << "from " << e0;
  // In parts (the split update) the term is summed like the rest: the same first step.
  auto a1 = small_net(), a2 = small_net();
  PpoConfig c1 = cfg, c2 = cfg;
  c2.minibatch_parts = 2;
  PpoUpdate p1(a1, c1), p2(a2, c2);
  Rng r1(9), r2(9);
  (void)p1.update(st, r1);
  (void)p2.update(st, r2);
  const auto f1 = flat_actor(a1), f2 = flat_actor(a2);
  ASSERT_EQ(f1.size(), f2.size());
  for (std::size_t i = 0; i < f1.size(); ++i) EXPECT_NEAR(f1[i], f2[i], 1e-5);
}

/// The same error over the samples whose weight is above 0.5 (`low` false) or not (`low` true).
double reference_error_where(ActorCritic ac, const RolloutStorage& st, bool low) {
  torch::NoGradGuard ng;
  auto obs = torch::from_blob(const_cast<float*>(st.actor_obs.data()), {static_cast<long>(st.samples()), kObs}, torch::kFloat32);
  auto mu = ac->actor->forward(obs).contiguous();
  const float* m = mu.data_ptr<float>();
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t s = 0; s < st.samples(); ++s) {
    if ((st.reference_weight[s] > 0.5f) == low) continue;
    ++n;
    for (int j = 0; j < RolloutStorage::kReferenceDims; ++j) {
      const double e = m[s * kAct + static_cast<std::size_t>(j)] - st.reference[s * RolloutStorage::kReferenceDims + j];
      sum += e * e;
    }
  }
  return sum / (static_cast<double>(n) * RolloutStorage::kReferenceDims);
}

TEST(GaitBc, AlphaWeightsLeaveTheZeroWeightSamplesAloneAndWeightOneIsTheUnweightedTerm) {
  RolloutStorage st = silent_rollout();
  st.enable_reference_weight();
  PpoConfig cfg;
  cfg.epochs = 4;
  cfg.minibatches = 2;
  cfg.minibatch_parts = 1;
  cfg.lr = 3e-3;
  cfg.gait_bc = 1.0;
  // All weights 1: the same update, bit for bit, as the unweighted term.
  {
    RolloutStorage ones = st;
    std::fill(ones.reference_weight.begin(), ones.reference_weight.end(), 1.f);
    RolloutStorage plain = silent_rollout();
    auto a1 = small_net(), a2 = small_net();
    PpoUpdate p1(a1, cfg), p2(a2, cfg);
    Rng r1(4), r2(4);
    (void)p1.update(ones, r1);
    (void)p2.update(plain, r2);
    EXPECT_EQ(flat_actor(a1), flat_actor(a2));
  }
  // All weights 0: the term is silent and the actor does not move.
  {
    auto ac = small_net();
    const auto before = flat_actor(ac);
    PpoUpdate ppo(ac, cfg);
    Rng rng(4);
    (void)ppo.update(st, rng);  // reference_weight all 0 after enable_reference_weight()
    EXPECT_EQ(flat_actor(ac), before);
  }
  // Half the samples at weight 1 (the rest at 0), with targets that differ between the halves:
  // the weighted half is fitted, the other half's error is not driven to its targets.
  for (std::size_t s = 0; s < st.samples(); ++s) st.reference_weight[s] = (s % 2 == 0) ? 1.f : 0.f;
  for (std::size_t s = 1; s < st.samples(); s += 2)
    for (int j = 0; j < RolloutStorage::kReferenceDims; ++j) st.reference[s * RolloutStorage::kReferenceDims + j] += 2.f;
  auto ac = small_net();
  PpoUpdate ppo(ac, cfg);
  const double hi0 = reference_error_where(ac, st, false), lo0 = reference_error_where(ac, st, true);
  Rng rng(4);
  for (int k = 0; k < 60; ++k) (void)ppo.update(st, rng);
  const double hi = reference_error_where(ac, st, false), lo = reference_error_where(ac, st, true);
  EXPECT_LT(hi, 0.1 * hi0) << "weighted samples: from " << hi0;
  EXPECT_GT(lo, 0.5 * lo0) << "unweighted samples: from " << lo0;  // their +2 targets stay far
}

TEST(GaitBc, AStorageWithoutTargetsIsRefusedByName) {
  RolloutStorage st(kSteps, kEnvs, kObs, 0, kAct);  // no enable_reference()
  st.compute_returns(std::vector<float>(kEnvs, 0.f), 0.99, 0.95);
  auto ac = small_net();
  PpoConfig cfg;
  cfg.gait_bc = 0.5;
  PpoUpdate ppo(ac, cfg);
  Rng rng(1);
  try {
    (void)ppo.update(st, rng);
    FAIL() << "expected a refusal";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.gait_bc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trainer
