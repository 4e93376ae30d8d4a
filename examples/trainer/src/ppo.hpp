// ppo.hpp — the PPO update (clipped surrogate, clipped value loss, entropy bonus, global grad-norm
// clip, optional KL-adaptive learning rate) on one RolloutStorage. Owns the actor-critic's Adam
// optimizer and the learning rate; a GradientReducer runs between backward() and the clip/step.
// With ppo.minibatch_parts = K > 1 each minibatch's gradient is the sum of K part gradients, each
// over a contiguous share of the minibatch, in part order; the parts are computed by the updating
// thread and by any thread that joins through help() (the discriminator thread once its own update
// is done), so the second core works on PPO as soon as it is free, and the result does not depend
// on which thread computed which part.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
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

  /// Lets help() calls join the next update() (call before starting the helping thread); update()
  /// closes it again when it returns. A no-op with minibatch_parts = 1.
  void open_for_helpers();
  /// From another thread: computes minibatch parts of the update in progress until it ends (returns
  /// at once if open_for_helpers was not called). The thread's intra-op setting should be update()'s.
  void help();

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
    torch::Tensor obs, cobs, act, mu, logp, val, adv, ret, old_std, ref, ref_w;  ///< ref: ppo.gait_bc targets
    bool separate_critic = false;
  };
  /// One minibatch's clipped surrogate, value loss, entropy, their weighted sum, and the KL
  /// from the rollout's policy (no gradient).
  struct MinibatchLoss {
    torch::Tensor loss, surr, vloss, entropy;
    double kl = 0;
  };
  MinibatchLoss minibatch_loss(const Batch& b, const torch::Tensor& idx);
  /// The per-sample terms both losses reduce: the clipped surrogate −min(ρA, clip(ρ)A), the
  /// clipped value error max((v − R)², (v_clip − R)²), the KL integrand per action dimension (no
  /// grad) and the entropy of σ, for rows `ix` with advantages `ad`.
  struct SampleTerms {
    torch::Tensor surr, vloss, kl, entropy, bc;  ///< bc: ppo.gait_bc's per-sample squared error (undefined when off)
  };
  SampleTerms sample_terms(const Batch& b, const torch::Tensor& ix, const torch::Tensor& ad);
  /// ppo.schedule = adaptive: lr ÷ 1.5 when the minibatch's KL exceeds 2 × desired_kl, × 1.5 when it
  /// is below half of it (lr kept in [1e-5, 1e-2]); a non-finite KL changes nothing.
  void adapt_lr(double kl);
  /// The minibatch `idx` in minibatch_parts parts (advantages normalized over the whole
  /// minibatch first): part k's surrogate and value-loss sums over its samples divided by the
  /// minibatch's size, the entropy bonus in part 0 only, so the parts' losses and gradients sum
  /// to the whole minibatch's. The parts go to this thread and any helper (run_parts); the summed
  /// gradients are left in the parameters' .grad, the summed losses returned.
  MinibatchLoss split_minibatch_gradients(const Batch& b, const torch::Tensor& idx);
  /// One part's losses (sums × inv_n; the entropy bonus only `with_entropy`), its gradient with
  /// respect to every parameter (torch::autograd::grad: .grad is not touched, so parts may run
  /// concurrently) and its KL sum (no grad).
  struct PartGradients {
    torch::Tensor surr, vloss, entropy;
    std::vector<torch::Tensor> grads;
    double kl_sum = 0;
  };
  PartGradients part_gradients(const Batch& b, const torch::Tensor& ix, const torch::Tensor& ad, double inv_n,
                               bool with_entropy);

  /// Parts 0..count-1 of one minibatch by `job`, claimed one at a time by this thread and helpers.
  void run_parts(const std::function<void(int)>& job, int count);

  ActorCritic ac_;
  PpoConfig cfg_;
  /// The helpers' meeting point: the current minibatch's job, its next unclaimed and finished parts.
  struct Crew {
    std::mutex m;
    std::condition_variable cv;
    bool open = false;
    const std::function<void(int)>* job = nullptr;
    int parts = 0, next = 0, done = 0;
  } crew_;
  std::unique_ptr<torch::optim::Adam> opt_;
  double lr_;
  GradientReducer reduce_;
  bool shared_kl_ = false;
};

}  // namespace trainer
