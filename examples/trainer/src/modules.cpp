// modules.cpp — networks, (de)serialization and the gradient-reducer seam (see modules.hpp).
#include "modules.hpp"

#include <dlfcn.h>

#include <algorithm>

#include "trainer/rl_core.hpp"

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

void reduce_gradients(const std::vector<torch::Tensor>& params, const GradientReducer& reduce, float* extra,
                      std::size_t n_extra) {
  if (!reduce) return;
  std::size_t total = 0;
  for (const auto& p : params)
    if (p.grad().defined()) total += static_cast<std::size_t>(p.grad().numel());
  std::vector<float> flat(total + n_extra);
  std::copy(extra, extra + n_extra, flat.begin() + static_cast<std::ptrdiff_t>(total));
  std::size_t at = 0;
  for (const auto& p : params) {
    if (!p.grad().defined()) continue;
    auto g = p.grad().contiguous();
    std::copy(g.data_ptr<float>(), g.data_ptr<float>() + g.numel(), flat.begin() + static_cast<std::ptrdiff_t>(at));
    at += static_cast<std::size_t>(g.numel());
  }
  reduce(flat.data(), flat.size());
  std::copy(flat.begin() + static_cast<std::ptrdiff_t>(total), flat.end(), extra);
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

namespace {
constexpr char kAdamTag[] = "unirelo-adam-1";

std::vector<float> tensor_floats(const torch::Tensor& t) {
  if (!t.defined()) return {};
  auto c = t.detach().to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

torch::Tensor floats_like(const std::vector<float>& v, const torch::Tensor& param, ByteReader& r, const char* what) {
  if (v.size() != static_cast<std::size_t>(param.numel()))
    r.fail(std::string(what) + " holds " + std::to_string(v.size()) + " values, the parameter " +
           std::to_string(param.numel()));
  for (float x : v)
    if (!std::isfinite(x)) r.fail(std::string(what) + " holds a non-finite value");
  return torch::from_blob(const_cast<float*>(v.data()), param.sizes(), torch::kFloat32).clone();
}
}  // namespace

std::string optim_bytes(const torch::optim::Adam& o) {
  ByteWriter w;
  w.str(kAdamTag);
  w.pod<std::uint64_t>(o.param_groups().size());
  for (const auto& g : o.param_groups()) {
    w.pod<std::uint64_t>(g.params().size());
    for (const auto& p : g.params()) {
      const auto it = o.state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
      const bool has = it != o.state().end();
      w.pod<std::uint8_t>(has ? 1 : 0);
      if (!has) continue;
      const auto& st = static_cast<const torch::optim::AdamParamState&>(*it->second);
      w.pod<std::int64_t>(st.step());
      w.vec(tensor_floats(st.exp_avg()));
      w.vec(tensor_floats(st.exp_avg_sq()));
      w.vec(tensor_floats(st.max_exp_avg_sq()));
    }
  }
  return w.take();
}

void optim_load(torch::optim::Adam& o, const std::string& bytes) {
  const std::string tag(kAdamTag);
  if (bytes.size() < 8 + tag.size() || bytes.compare(8, tag.size(), tag) != 0) {
    // an older checkpoint: torch's own archive
    torch::serialize::InputArchive ar;
    std::istringstream is(bytes);
    ar.load_from(is);
    o.load(ar);
    return;
  }
  ByteReader r(bytes, "optimizer state");
  (void)r.str();
  const auto groups = r.pod<std::uint64_t>();
  if (groups != o.param_groups().size())
    r.fail(std::to_string(groups) + " parameter groups, the optimizer has " + std::to_string(o.param_groups().size()));
  std::vector<std::pair<std::string, std::unique_ptr<torch::optim::AdamParamState>>> loaded;
  for (const auto& g : o.param_groups()) {
    const auto n = r.pod<std::uint64_t>();
    if (n != g.params().size())
      r.fail(std::to_string(n) + " parameters in a group of " + std::to_string(g.params().size()));
    for (const auto& p : g.params()) {
      const auto has = r.pod<std::uint8_t>();
      if (has > 1) r.fail("state flag " + std::to_string(has));
      if (!has) continue;
      auto st = std::make_unique<torch::optim::AdamParamState>();
      const auto step = r.pod<std::int64_t>();
      if (step < 0) r.fail("Adam step " + std::to_string(step) + " is negative");
      st->step(step);
      st->exp_avg(floats_like(r.vec<float>(), p, r, "exp_avg"));
      st->exp_avg_sq(floats_like(r.vec<float>(), p, r, "exp_avg_sq"));
      const auto mx = r.vec<float>();
      if (!mx.empty()) st->max_exp_avg_sq(floats_like(mx, p, r, "max_exp_avg_sq"));
      loaded.emplace_back(c10::guts::to_string(p.unsafeGetTensorImpl()), std::move(st));
    }
  }
  if (!r.done()) r.fail("trailing bytes");
  o.state().clear();
  for (auto& [key, st] : loaded) o.state()[key] = std::move(st);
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
