// ppo.hpp — the PPO update (clipped surrogate, clipped value loss, entropy bonus, global grad-norm
// clip, optional KL-adaptive learning rate) on one RolloutStorage. Owns the actor-critic's Adam
// optimizer and the learning rate; a GradientReducer runs between backward() and the clip/step.
// With ppo.update_threads = K > 1 each minibatch's gradient is the sum of K part gradients, each
// over a contiguous share of the minibatch on its own thread (one intra-op thread each).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "modules.hpp"
#include "rollout_storage.hpp"

namespace trainer {

class PpoUpdate {
 public:
  PpoUpdate(ActorCritic ac, const PpoConfig& cfg);

  /// Epochs × minibatches over the storage (permutations drawn from rng). Returns
  /// {policy loss, value loss, entropy, KL, lr, mean action std}. Non-finite minibatches are skipped
  /// and reported through `warn`.
  std::vector<double> update(const RolloutStorage& storage, Rng& rng);

  [[nodiscard]] double lr() const noexcept { return lr_; }
  void set_lr(double lr);
  [[nodiscard]] std::string optimizer_bytes() const { return optim_bytes(*opt_); }
  void load_optimizer(const std::string& bytes) { optim_load(*opt_, bytes); }
  void set_gradient_reducer(GradientReducer r) { reduce_ = std::move(r); }
  /// Data-parallel mode: each minibatch's KL rides at the end of the gradient buffer, so the
  /// reducer (a mean over ranks) averages it in the same all-reduce; the adaptive learning rate and
  /// the log read the mean (in float). Every rank then takes part in every minibatch's all-reduce:
  /// a rank whose loss is not finite sends NaN gradients (and KL), so all ranks skip that step.
  void share_kl_with_gradients() { shared_kl_ = true; }
  std::function<void(const std::string&)> warn = [](const std::string&) {};

 private:
  /// The rollout as tensors (views of the storage) and the policy's σ before the update.
  struct Batch {
    torch::Tensor obs, cobs, act, mu, logp, val, adv, ret, old_std;
    bool separate_critic = false;
  };
  /// One minibatch's clipped surrogate, value loss, entropy, their weighted sum, and the KL
  /// from the rollout's policy (no gradient).
  struct MinibatchLoss {
    torch::Tensor loss, surr, vloss, entropy;
    double kl = 0;
  };
  MinibatchLoss minibatch_loss(const Batch& b, const torch::Tensor& idx);
  /// The minibatch `idx` in update_threads parts (advantages normalized over the whole
  /// minibatch first): part k's surrogate and value-loss sums over its samples divided by the
  /// minibatch's size, the entropy bonus in part 0 only, so the parts' losses and gradients sum
  /// to the whole minibatch's. Parts 1.. run on their own threads; the summed gradients are left in
  /// the parameters' .grad, the summed losses returned (their `loss` a 0-dim tensor of the sum).
  MinibatchLoss split_minibatch_gradients(const Batch& b, const torch::Tensor& idx);

  ActorCritic ac_;
  PpoConfig cfg_;
  std::unique_ptr<torch::optim::Adam> opt_;
  double lr_;
  GradientReducer reduce_;
  bool shared_kl_ = false;
};

}  // namespace trainer
