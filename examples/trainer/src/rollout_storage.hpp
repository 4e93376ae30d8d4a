// rollout_storage.hpp — one iteration's on-policy data, [T, N] time-major and env-contiguous:
// actor and critic observations (normalized), actions, their log-probabilities and means, values,
// rewards (scaled, time-outs bootstrapped by the runner) and episode ends; GAE on top. Torch-free.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "trainer/rl_core.hpp"

namespace trainer {

class RolloutStorage {
 public:
  RolloutStorage() = default;
  /// critic_dim == 0: the critic reads the actor observation (no separate buffer).
  RolloutStorage(int steps, int num_envs, int actor_dim, int critic_dim, int action_dim)
      : T_(steps), N_(num_envs), O_(actor_dim), C_(critic_dim), A_(action_dim) {
    const auto TN = static_cast<std::size_t>(T_) * N_;
    actor_obs.resize(TN * O_);
    critic_obs.resize(TN * C_);
    actions.resize(TN * A_);
    means.resize(TN * A_);
    log_probs.resize(TN);
    values.resize(TN);
    rewards.resize(TN);
    dones.resize(TN);
  }

  [[nodiscard]] int steps() const noexcept { return T_; }
  [[nodiscard]] int num_envs() const noexcept { return N_; }
  [[nodiscard]] int actor_dim() const noexcept { return O_; }
  [[nodiscard]] int critic_dim() const noexcept { return C_ > 0 ? C_ : O_; }
  [[nodiscard]] int action_dim() const noexcept { return A_; }
  [[nodiscard]] bool separate_critic() const noexcept { return C_ > 0; }
  [[nodiscard]] std::size_t samples() const noexcept { return static_cast<std::size_t>(T_) * N_; }
  /// Flat index of (step t, env e).
  [[nodiscard]] std::size_t at(int t, int e) const noexcept { return static_cast<std::size_t>(t) * N_ + e; }
  /// The critic inputs of every sample (the actor's when there is no privileged group).
  [[nodiscard]] const std::vector<float>& critic_inputs() const noexcept { return C_ > 0 ? critic_obs : actor_obs; }

  /// GAE(γ, λ) over the stored rollout with V(s_T) = last_values (see compute_gae).
  void compute_returns(const std::vector<float>& last_values, double gamma, double lam) {
    compute_gae(rewards, values, dones, last_values, T_, N_, gamma, lam, advantages, returns);
  }

  /// ppo.gait_bc: per sample the swing reference's 12 leg targets in action units (allocated by
  /// the trainer only when the term is on; empty otherwise).
  static constexpr int kReferenceDims = 12;
  void enable_reference() { reference.assign(samples() * kReferenceDims, 0.f); }
  /// ppo.gait_bc_alpha: per sample the weight of its term, α of the state (allocated only then).
  void enable_reference_weight() { reference_weight.assign(samples(), 0.f); }

  std::vector<float> actor_obs, critic_obs, actions, means, log_probs, values, rewards, reference, reference_weight;
  std::vector<std::uint8_t> dones;
  std::vector<float> advantages, returns;  ///< filled by compute_returns

 private:
  int T_ = 0, N_ = 0, O_ = 0, C_ = 0, A_ = 0;
};

}  // namespace trainer
