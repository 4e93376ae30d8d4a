// ppo.cpp — the PPO update (see ppo.hpp).
#include "ppo.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

namespace trainer {

PpoUpdate::PpoUpdate(ActorCritic ac, const PpoConfig& cfg)
    : ac_(std::move(ac)), cfg_(cfg),
      opt_(std::make_unique<torch::optim::Adam>(ac_->parameters(), torch::optim::AdamOptions(cfg.lr))), lr_(cfg.lr) {}

void PpoUpdate::set_lr(double lr) {
  lr_ = lr;
  for (auto& g : opt_->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr_);
}

void PpoUpdate::adapt_lr(double kl) {
  if (cfg_.schedule != "adaptive" || !std::isfinite(kl)) return;
  if (kl > 2.0 * cfg_.desired_kl)
    set_lr(std::max(1e-5, lr_ / 1.5));
  else if (kl < 0.5 * cfg_.desired_kl && kl > 0.0)
    set_lr(std::min(1e-2, lr_ * 1.5));
}

PpoUpdate::SampleTerms PpoUpdate::sample_terms(const Batch& b, const torch::Tensor& ix, const torch::Tensor& ad) {
  SampleTerms t;
  auto o = b.obs.index_select(0, ix);
  auto co = b.separate_critic ? b.cobs.index_select(0, ix) : o;
  auto a = b.act.index_select(0, ix);
  auto lp_old = b.logp.index_select(0, ix);
  auto v_old = b.val.index_select(0, ix);
  auto r = b.ret.index_select(0, ix);
  auto mu = ac_->actor->forward(o);
  auto log_std = ac_->log_std;
  auto std_ = log_std.exp();
  auto lp = (-0.5 * ((a - mu) / std_).pow(2) - log_std - 0.5 * std::log(2.0 * M_PI)).sum(1);
  auto ratio = (lp - lp_old).exp();
  t.surr = -torch::min(ratio * ad, ratio.clamp(1.0 - cfg_.clip, 1.0 + cfg_.clip) * ad);
  auto v = ac_->critic->forward(co).squeeze(1);
  auto v_clip = v_old + (v - v_old).clamp(-cfg_.clip, cfg_.clip);
  t.vloss = torch::max((v - r).pow(2), (v_clip - r).pow(2));
  t.entropy = (log_std + 0.5 * std::log(2.0 * M_PI * M_E)).sum();
  if (b.ref.defined())
    t.bc = (mu.slice(1, 0, RolloutStorage::kReferenceDims) - b.ref.index_select(0, ix)).pow(2).mean(1);
  if (b.ref_w.defined()) t.bc = t.bc * b.ref_w.index_select(0, ix);
  torch::NoGradGuard ng;
  auto mo = b.mu.index_select(0, ix);
  t.kl = torch::log(std_ / b.old_std) + (b.old_std.pow(2) + (mo - mu).pow(2)) / (2.0 * std_.pow(2)) - 0.5;
  return t;
}

PpoUpdate::MinibatchLoss PpoUpdate::minibatch_loss(const Batch& b, const torch::Tensor& idx) {
  MinibatchLoss out;
  auto ad = b.adv.index_select(0, idx);
  ad = (ad - ad.mean()) / (ad.std() + 1e-8);
  const SampleTerms t = sample_terms(b, idx, ad);
  out.surr = t.surr.mean();
  out.vloss = t.vloss.mean();
  out.entropy = t.entropy;
  out.loss = out.surr + cfg_.value_coef * out.vloss - cfg_.entropy_coef * out.entropy;
  if (t.bc.defined()) out.loss = out.loss + cfg_.gait_bc * t.bc.mean();
  out.kl = t.kl.sum(1).mean().item<double>();
  return out;
}

PpoUpdate::PartGradients PpoUpdate::part_gradients(const Batch& b, const torch::Tensor& ix, const torch::Tensor& ad,
                                                    double inv_n, bool with_entropy) {
  PartGradients p;
  const SampleTerms t = sample_terms(b, ix, ad);
  p.surr = t.surr.sum() * inv_n;
  p.vloss = t.vloss.sum() * inv_n;
  auto loss = p.surr + cfg_.value_coef * p.vloss;
  if (t.bc.defined()) loss = loss + cfg_.gait_bc * t.bc.sum() * inv_n;
  if (with_entropy) {
    p.entropy = t.entropy;
    loss = loss - cfg_.entropy_coef * p.entropy;
  }
  p.grads = torch::autograd::grad({loss}, ac_->parameters());
  p.kl_sum = t.kl.sum().item<double>();
  return p;
}

void PpoUpdate::open_for_helpers() {
  if (cfg_.minibatch_parts <= 1) return;
  std::lock_guard<std::mutex> lk(crew_.m);
  crew_.open = true;
}

void PpoUpdate::help() {
  std::unique_lock<std::mutex> lk(crew_.m);
  for (;;) {
    crew_.cv.wait(lk, [&] { return !crew_.open || (crew_.job != nullptr && crew_.next < crew_.parts); });
    if (!crew_.open) return;
    const int k = crew_.next++;
    const auto* job = crew_.job;  // stays valid until every claimed part is done
    lk.unlock();
    (*job)(k);
    lk.lock();
    ++crew_.done;
    crew_.cv.notify_all();
  }
}

void PpoUpdate::run_parts(const std::function<void(int)>& job, int count) {
  std::unique_lock<std::mutex> lk(crew_.m);
  crew_.job = &job;
  crew_.parts = count;
  crew_.next = crew_.done = 0;
  crew_.cv.notify_all();
  while (crew_.next < crew_.parts) {
    const int k = crew_.next++;
    lk.unlock();
    job(k);
    lk.lock();
    ++crew_.done;
  }
  crew_.cv.wait(lk, [&] { return crew_.done == crew_.parts; });  // a helper's part still running
  crew_.job = nullptr;
}

PpoUpdate::MinibatchLoss PpoUpdate::split_minibatch_gradients(const Batch& b, const torch::Tensor& idx) {
  const std::int64_t n = idx.size(0);
  const int K = static_cast<int>(std::min<std::int64_t>(std::max(1, cfg_.minibatch_parts), n));
  const double inv_n = 1.0 / static_cast<double>(n);
  torch::Tensor ad_all;
  {
    torch::NoGradGuard ng;
    auto ad = b.adv.index_select(0, idx);
    ad_all = (ad - ad.mean()) / (ad.std() + 1e-8);
  }
  std::vector<PartGradients> parts(static_cast<std::size_t>(K));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(K));
  const std::function<void(int)> job = [&](int k) {
    try {
      const std::int64_t lo = n * k / K, hi = n * (k + 1) / K;
      parts[static_cast<std::size_t>(k)] = part_gradients(b, idx.slice(0, lo, hi), ad_all.slice(0, lo, hi), inv_n, k == 0);
    } catch (...) {
      errors[static_cast<std::size_t>(k)] = std::current_exception();
    }
  };
  run_parts(job, K);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  // Sums in part order (deterministic): gradients into .grad, the losses and KL into the figures.
  torch::NoGradGuard ng;
  const auto params = ac_->parameters();
  for (std::size_t i = 0; i < params.size(); ++i) {
    auto g = parts[0].grads[i];
    for (int k = 1; k < K; ++k) g = g + parts[static_cast<std::size_t>(k)].grads[i];
    params[i].mutable_grad() = g;
  }
  MinibatchLoss out;
  out.surr = parts[0].surr.detach();
  out.vloss = parts[0].vloss.detach();
  out.kl = parts[0].kl_sum;
  for (int k = 1; k < K; ++k) {
    out.surr = out.surr + parts[static_cast<std::size_t>(k)].surr.detach();
    out.vloss = out.vloss + parts[static_cast<std::size_t>(k)].vloss.detach();
    out.kl += parts[static_cast<std::size_t>(k)].kl_sum;
  }
  out.kl *= inv_n;
  out.entropy = parts[0].entropy.detach();
  out.loss = out.surr + cfg_.value_coef * out.vloss - cfg_.entropy_coef * out.entropy;
  return out;
}

std::vector<double> PpoUpdate::update(const RolloutStorage& st, Rng& rng) {
  struct CloseCrew {  // helpers return when the update ends, also by an exception
    Crew& c;
    ~CloseCrew() {
      std::lock_guard<std::mutex> lk(c.m);
      c.open = false;
      c.cv.notify_all();
    }
  } close_crew{crew_};
  ac_->train();
  const auto S = static_cast<std::int64_t>(st.samples());
  const int O = st.actor_dim(), C = st.critic_dim(), A = st.action_dim();
  Batch b;
  b.obs = blob(st.actor_obs.data(), S, O);
  b.cobs = blob(st.critic_inputs().data(), S, C);
  b.act = blob(st.actions.data(), S, A);
  b.mu = blob(st.means.data(), S, A);
  b.logp = blob(st.log_probs.data(), S, 1).squeeze(1);
  b.val = blob(st.values.data(), S, 1).squeeze(1);
  b.adv = blob(st.advantages.data(), S, 1).squeeze(1);
  b.ret = blob(st.returns.data(), S, 1).squeeze(1);
  b.separate_critic = st.separate_critic();
  if (cfg_.gait_bc > 0) {
    if (st.reference.size() != static_cast<std::size_t>(S) * RolloutStorage::kReferenceDims || A < RolloutStorage::kReferenceDims)
      throw std::logic_error("ppo.gait_bc: the rollout storage holds no swing-reference targets (" +
                             std::to_string(st.reference.size()) + " values for " + std::to_string(S) + " samples)");
    b.ref = blob(st.reference.data(), S, RolloutStorage::kReferenceDims);
    if (!st.reference_weight.empty()) {
      if (st.reference_weight.size() != static_cast<std::size_t>(S))
        throw std::logic_error("ppo.gait_bc_alpha: " + std::to_string(st.reference_weight.size()) + " sample weights for " +
                               std::to_string(S) + " samples");
      b.ref_w = blob(st.reference_weight.data(), S, 1).squeeze(1);
    }
  }
  {
    torch::NoGradGuard ng;
    b.old_std = ac_->log_std.exp().clone();
  }
  const int M = cfg_.minibatches;
  const std::int64_t mb = S / M;
  double sp = 0, sv = 0, se = 0, sk = 0;
  int count = 0;
  std::vector<std::int64_t> perm(static_cast<std::size_t>(S));
  for (int ep = 0; ep < cfg_.epochs; ++ep) {
    for (std::int64_t i = 0; i < S; ++i) perm[static_cast<std::size_t>(i)] = i;
    for (std::int64_t i = S - 1; i > 0; --i)
      std::swap(perm[static_cast<std::size_t>(i)],
                perm[static_cast<std::size_t>(rng_below(rng, static_cast<std::uint64_t>(i + 1)))]);
    auto t_perm = torch::from_blob(perm.data(), {S}, torch::kInt64);
    for (int m = 0; m < M; ++m) {
      auto idx = t_perm.slice(0, m * mb, (m + 1) * mb);
      const bool split = cfg_.minibatch_parts > 1;  // split: the parts' summed gradients are in .grad
      const MinibatchLoss l = split ? split_minibatch_gradients(b, idx) : minibatch_loss(b, idx);
      double kl_v = l.kl;
      const double lv = l.loss.item<double>();
      const bool finite_loss = std::isfinite(lv);
      if (!finite_loss && !shared_kl_) {
        warn("non-finite PPO loss: minibatch skipped");
        continue;
      }
      if (!split) opt_->zero_grad();
      if (finite_loss) {
        if (!split) l.loss.backward();
      } else {
        warn("non-finite PPO loss: minibatch skipped on every rank");
        poison_gradients(ac_->parameters());
      }
      float kl_f = finite_loss ? static_cast<float>(kl_v) : std::nanf("");
      reduce_gradients(ac_->parameters(), reduce_, shared_kl_ ? &kl_f : nullptr, shared_kl_ ? 1 : 0);
      if (shared_kl_) kl_v = kl_f;
      adapt_lr(kl_v);  // after the backward pass, which does not read the rate: only the step below does
      bool grads_ok = true;
      for (const auto& p : ac_->parameters())
        if (p.grad().defined() && !torch::isfinite(p.grad()).all().item<bool>()) grads_ok = false;
      if (!grads_ok) {
        warn("non-finite PPO gradient: step skipped");
        opt_->zero_grad();
        continue;
      }
      torch::nn::utils::clip_grad_norm_(ac_->parameters(), cfg_.max_grad_norm);
      opt_->step();
      sp += l.surr.item<double>();
      sv += l.vloss.item<double>();
      se += l.entropy.item<double>();
      sk += kl_v;
      ++count;
    }
  }
  ac_->eval();
  const double c = count > 0 ? count : 1;
  double mean_std;
  {
    torch::NoGradGuard ng;
    mean_std = ac_->log_std.exp().mean().item<double>();
  }
  return {sp / c, sv / c, se / c, sk / c, lr_, mean_std};
}

}  // namespace trainer
