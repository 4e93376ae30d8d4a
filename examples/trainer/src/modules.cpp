// modules.cpp — networks, (de)serialization and the gradient-reducer seam (see modules.hpp).
#include "modules.hpp"

#include <dlfcn.h>

#include <algorithm>

namespace trainer {

MlpImpl::MlpImpl(int in, const std::vector<int>& hidden, int out) {
  int prev = in;
  std::vector<int> sizes = hidden;
  sizes.push_back(out);
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    layers.push_back(register_module("l" + std::to_string(i), torch::nn::Linear(prev, sizes[i])));
    prev = sizes[i];
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i < layers.size(); ++i) {
    x = layers[i]->forward(x);
    if (i + 1 < layers.size()) x = torch::elu(x);
  }
  return x;
}

ActorCriticImpl::ActorCriticImpl(int actor_obs, int critic_obs, int act, const PolicyConfig& p)
    : actor(register_module("actor", Mlp(actor_obs, p.actor_hidden, act))),
      critic(register_module("critic", Mlp(critic_obs, p.critic_hidden, 1))) {
  log_std = register_parameter("log_std", torch::full({act}, std::log(p.init_std)));
  // Small output layer: the untrained mean action is ~0 (the PD default pose) instead of a random
  // obs-dependent offset (the usual PPO detail, e.g. 0.01-gain policy heads).
  torch::NoGradGuard ng;
  auto& head = actor->layers.back();
  head->weight.mul_(0.01);
  head->bias.zero_();
}

void reduce_gradients(const std::vector<torch::Tensor>& params, const GradientReducer& reduce) {
  if (!reduce) return;
  std::size_t total = 0;
  for (const auto& p : params)
    if (p.grad().defined()) total += static_cast<std::size_t>(p.grad().numel());
  std::vector<float> flat(total);
  std::size_t at = 0;
  for (const auto& p : params) {
    if (!p.grad().defined()) continue;
    auto g = p.grad().contiguous();
    std::copy(g.data_ptr<float>(), g.data_ptr<float>() + g.numel(), flat.begin() + static_cast<std::ptrdiff_t>(at));
    at += static_cast<std::size_t>(g.numel());
  }
  reduce(flat.data(), flat.size());
  at = 0;
  torch::NoGradGuard ng;
  for (const auto& p : params) {
    if (!p.grad().defined()) continue;
    const auto n = p.grad().numel();
    p.grad().copy_(torch::from_blob(flat.data() + at, p.grad().sizes(), torch::kFloat32));
    at += static_cast<std::size_t>(n);
  }
}

void poison_gradients(const std::vector<torch::Tensor>& params) {
  torch::NoGradGuard ng;
  for (auto p : params) {
    if (p.grad().defined())
      p.mutable_grad().fill_(std::nanf(""));
    else
      p.mutable_grad() = torch::full_like(p, std::nanf(""));
  }
}

std::string module_bytes(const torch::nn::Module& m) {
  torch::serialize::OutputArchive ar;
  m.save(ar);
  std::ostringstream os;
  ar.save_to(os);
  return os.str();
}

void module_load(torch::nn::Module& m, const std::string& bytes) {
  torch::serialize::InputArchive ar;
  std::istringstream is(bytes);
  ar.load_from(is);
  m.load(ar);
}

std::string optim_bytes(const torch::optim::Optimizer& o) {
  torch::serialize::OutputArchive ar;
  o.save(ar);
  std::ostringstream os;
  ar.save_to(os);
  return os.str();
}

void optim_load(torch::optim::Optimizer& o, const std::string& bytes) {
  torch::serialize::InputArchive ar;
  std::istringstream is(bytes);
  ar.load_from(is);
  o.load(ar);
}

/// OpenBLAS (Debian's libtorch BLAS with libopenblas0-pthread) keeps its own thread pool, which
/// torch::set_num_threads does not size. Its idle workers spin and took CPU from the simulator's
/// TBB threads, and two concurrent GEMMs (PPO and discriminator updates run side by side) contended
/// for it: 0.29 s instead of 0.07 s per update.
void limit_blas_threads(int threads) {
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(std::max(1, threads));
}

}  // namespace trainer
