// modules.hpp — the learner's networks (torch): the ELU MLP, the actor-critic with separate actor
// and critic input sizes, (de)serialization of modules and optimizers, and the gradient-reducer
// seam between backward() and the optimizer step. Internal to the trainer (torch in this header).
#pragma once

#include <torch/torch.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "trainer/config.hpp"

namespace trainer {

/// ELU MLP with a linear output layer; layers registered as l0, l1, ... (export reads them by name).
struct MlpImpl : torch::nn::Module {
  MlpImpl(int in, const std::vector<int>& hidden, int out);
  torch::Tensor forward(torch::Tensor x);
  std::vector<torch::nn::Linear> layers;
};
TORCH_MODULE(Mlp);

/// Gaussian policy π(a|o) = N(μ_actor(o), diag(exp(log_std))²) and value V(o_critic). The critic's
/// input may be larger than the actor's (privileged group, PolicyConfig::privileged_critic).
struct ActorCriticImpl : torch::nn::Module {
  ActorCriticImpl(int actor_obs, int critic_obs, int act, const PolicyConfig& p);
  Mlp actor, critic;
  torch::Tensor log_std;
};
TORCH_MODULE(ActorCritic);

/// Called with every gradient of one network flattened into one contiguous buffer, between
/// backward() and clipping/stepping (e.g. an MPI all-reduce average). Null = identity.
using GradientReducer = std::function<void(float* data, std::size_t count)>;

/// Applies `reduce` to the gradients of `params` through one flat buffer (no-op when null).
/// `extra` (n_extra floats) rides at the end of the same buffer and is reduced with it (PPO's KL).
void reduce_gradients(const std::vector<torch::Tensor>& params, const GradientReducer& reduce,
                      float* extra = nullptr, std::size_t n_extra = 0);
/// Sets every gradient of `params` to NaN (defining it if needed): a rank that has no valid
/// gradient still takes part in the all-reduce, and the NaN makes every rank skip the step.
void poison_gradients(const std::vector<torch::Tensor>& params);

[[nodiscard]] std::string module_bytes(const torch::nn::Module& m);
void module_load(torch::nn::Module& m, const std::string& bytes);
/// Adam state (per parameter, in parameter order: step, exp_avg, exp_avg_sq[, max_exp_avg_sq]) in
/// the trainer's own layout behind the tag "unirelo-adam-1". torch's archive keys that state by the
/// parameters' heap addresses, so two identical runs wrote different bytes; this layout holds only
/// values. optim_load also reads the torch archive of older checkpoints.
[[nodiscard]] std::string optim_bytes(const torch::optim::Adam& o);
/// @throws std::runtime_error for a malformed or mismatched state, c10::Error from an old archive.
void optim_load(torch::optim::Adam& o, const std::string& bytes);

/// A [rows, cols] float tensor viewing p (no copy).
inline torch::Tensor blob(float* p, std::int64_t rows, std::int64_t cols) {
  return torch::from_blob(p, {rows, cols}, torch::kFloat32);
}
inline torch::Tensor blob(const float* p, std::int64_t rows, std::int64_t cols) {
  return blob(const_cast<float*>(p), rows, cols);
}

[[nodiscard]] inline bool all_finite(const float* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

/// Sizes OpenBLAS's own thread pool like torch's (see modules.cpp); a no-op with another BLAS.
void limit_blas_threads(int threads);

}  // namespace trainer
