// ppo_threads_test.cpp — the PPO update in minibatch parts (ppo.minibatch_parts): each
// minibatch's gradient summed from its parts equals the single-thread gradient of the whole
// minibatch up to float summation order, the update's figures agree, and the split update is
// deterministic: the same bits whether a helper thread computes some of the parts or none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "ppo.hpp"
#include "trainer/rl_core.hpp"

namespace trainer {
namespace {

constexpr int kObs = 12, kAct = 3, kSteps = 8, kEnvs = 16;

/// A rollout of random (normalized-looking) inputs, actions near the policy and GAE returns.
RolloutStorage random_rollout(std::uint64_t seed) {
  RolloutStorage st(kSteps, kEnvs, kObs, 0, kAct);
  Rng r(seed);
  for (auto& x : st.actor_obs) x = static_cast<float>(rng_normal(r));
  for (auto& x : st.actions) x = static_cast<float>(0.5 * rng_normal(r));
  for (auto& x : st.means) x = static_cast<float>(0.1 * rng_normal(r));
  for (auto& x : st.log_probs) x = static_cast<float>(-3.0 + 0.5 * rng_normal(r));
  for (auto& x : st.values) x = static_cast<float>(rng_normal(r));
  for (auto& x : st.rewards) x = static_cast<float>(rng_normal(r));
  for (std::size_t i = 0; i < st.dones.size(); ++i) st.dones[i] = (i % 37) == 5 ? 1 : 0;
  st.compute_returns(std::vector<float>(kEnvs, 0.5f), 0.99, 0.95);
  return st;
}

struct UpdateRun {
  std::vector<std::vector<float>> grads;  ///< every minibatch's flat gradient, as the reducer saw it
  std::vector<double> stats;              ///< PpoUpdate::update's figures
  std::vector<float> params;              ///< every parameter after the update, flattened
};

UpdateRun run_update(int threads, int minibatches, bool helper = false) {
  PolicyConfig pc;
  pc.actor_hidden = {16, 8};
  pc.critic_hidden = {16, 8};
  pc.init_std = 0.7;
  torch::manual_seed(7);  // the same initial weights for every thread count
  ActorCritic ac(kObs, kObs, kAct, pc);
  PpoConfig cfg;
  cfg.epochs = 2;
  cfg.minibatches = minibatches;
  cfg.entropy_coef = 0.01;
  cfg.minibatch_parts = threads;
  PpoUpdate ppo(ac, cfg);
  UpdateRun out;
  ppo.set_gradient_reducer([&out](float* g, std::size_t n) { out.grads.emplace_back(g, g + n); });
  const RolloutStorage st = random_rollout(11);
  Rng rng(5);
  std::thread help;
  if (helper) {  // as the trainer does: the discriminator thread joins once its update is done
    ppo.open_for_helpers();
    help = std::thread([&ppo] { ppo.help(); });
  }
  out.stats = ppo.update(st, rng);
  if (helper) help.join();  // update() closed the crew: help() has returned
  for (const auto& p : ac->parameters()) {
    auto c = p.detach().contiguous();
    out.params.insert(out.params.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
  return out;
}

/// max |a − b| / max(max |a|, tiny).
double relative_gap(const std::vector<float>& a, const std::vector<float>& b) {
  double gap = 0, scale = 1e-12;
  for (std::size_t i = 0; i < a.size(); ++i) {
    gap = std::max(gap, std::abs(static_cast<double>(a[i]) - b[i]));
    scale = std::max(scale, std::abs(static_cast<double>(a[i])));
  }
  return gap / scale;
}

TEST(TrainerPpoThreads, SplitGradientEqualsTheWholeMinibatchGradient) {
  const UpdateRun one = run_update(1, 4);
  for (int threads : {2, 3}) {  // 3: parts of unequal size (32 samples per minibatch)
    const UpdateRun split = run_update(threads, 4, true);
    ASSERT_EQ(split.grads.size(), one.grads.size());
    // The first minibatch sees identical parameters: only the summation order differs.
    ASSERT_EQ(split.grads[0].size(), one.grads[0].size());
    EXPECT_LT(relative_gap(one.grads[0], split.grads[0]), 1e-5) << threads << " threads";
    EXPECT_GT(relative_gap(one.grads[0], std::vector<float>(one.grads[0].size(), 0.f)), 0.5);  // not all zero
    // Later minibatches follow parameters that differ by rounding only.
    for (std::size_t m = 1; m < one.grads.size(); ++m)
      EXPECT_LT(relative_gap(one.grads[m], split.grads[m]), 1e-3) << threads << " threads, minibatch " << m;
    ASSERT_EQ(split.stats.size(), one.stats.size());
    for (std::size_t k = 0; k < one.stats.size(); ++k)
      EXPECT_NEAR(split.stats[k], one.stats[k], 1e-4 * std::max(1.0, std::abs(one.stats[k])))
          << threads << " threads, figure " << k;
    EXPECT_LT(relative_gap(one.params, split.params), 1e-4) << threads << " threads";
  }
}

TEST(TrainerPpoThreads, SplitUpdateIsDeterministicWithOrWithoutAHelper) {
  const UpdateRun a = run_update(2, 4), b = run_update(2, 4, true), c = run_update(2, 4, true);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.stats, b.stats);
  EXPECT_EQ(a.grads, b.grads);
  EXPECT_EQ(b.params, c.params);
  const UpdateRun d = run_update(3, 4, true);  // more parts than threads
  EXPECT_EQ(d.params, run_update(3, 4).params);
}

TEST(TrainerPpoThreads, HelpReturnsAtOnceWhenTheCrewIsNotOpen) {
  PolicyConfig pc;
  pc.actor_hidden = {4};
  pc.critic_hidden = {4};
  PpoConfig cfg;
  cfg.minibatch_parts = 2;
  PpoUpdate ppo(ActorCritic(kObs, kObs, kAct, pc), cfg);
  ppo.help();  // no open_for_helpers: must not block
  cfg.minibatch_parts = 1;
  PpoUpdate single(ActorCritic(kObs, kObs, kAct, pc), cfg);
  single.open_for_helpers();  // a no-op with one part
  single.help();
  SUCCEED();
}

TEST(TrainerPpoThreads, MoreThreadsThanSamplesStillCoversEverySample) {
  // 128 samples in 64 minibatches of 2: at most two parts, the gradient still the whole minibatch's.
  const UpdateRun one = run_update(1, 64), split = run_update(8, 64, true);
  ASSERT_EQ(split.grads.size(), one.grads.size());
  EXPECT_LT(relative_gap(one.grads[0], split.grads[0]), 1e-5);
}

}  // namespace
}  // namespace trainer
