// amp.cpp — the gated AMP discriminators (see amp.hpp).
#include "amp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace trainer {
namespace {

/// The replay section starts with its capacity; the bytes that follow tell what it must be
/// (capacity, dim, head, size, data[capacity·dim], alpha[capacity]). A damaged capacity field is an
/// error here, not a silently dropped buffer.
void replay_capacity_consistent(const std::string& bytes, int capacity, const std::string& path) {
  ByteReader r(bytes, "checkpoint " + path + " section 'replay'");
  const int cap = r.pod<int>(), dim = r.pod<int>();
  (void)r.pod<int>();
  (void)r.pod<int>();
  const auto data_n = r.pod<std::uint64_t>();
  if (cap != capacity || cap < 1 || dim < 1 || data_n % static_cast<std::uint64_t>(dim) != 0 ||
      data_n / static_cast<std::uint64_t>(dim) != static_cast<std::uint64_t>(cap))
    r.fail("capacity field " + std::to_string(cap) + " does not match the " + std::to_string(data_n) +
           " stored values of " + std::to_string(dim) + " per window (corrupt)");
}

}  // namespace

AmpLearner::AmpLearner(int num_envs, int amp_dim, unirelo::GateMode mode, const AmpConfig& cfg, double gp_weight)
    : N_(num_envs), D_(amp_dim), mode_(mode), cfg_(cfg), w_gp_(gp_weight), norm_(amp_dim),
      replay_(cfg.replay_capacity, kMaxHorizon * amp_dim),
      history_(std::make_unique<unirelo::AmpHistory<float>>(num_envs, amp_dim, kMaxHorizon)),
      frame_(static_cast<std::size_t>(amp_dim)) {
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    horizon_[ui] = unirelo::branch_horizon(mode, i);
    if (horizon_[ui] == 0) continue;
    disc_[ui] = Mlp(horizon_[ui] * D_, cfg.disc_hidden, 1);
    opt_[ui] = std::make_unique<torch::optim::Adam>(
        disc_[ui]->parameters(), torch::optim::AdamOptions(cfg.disc_lr).weight_decay(cfg.weight_decay));
  }
}

void AmpLearner::mask_features(std::vector<int> indices) {
  for (const int d : indices)
    if (d < 0 || d >= D_)
      throw std::invalid_argument("amp.masked_joints: feature " + std::to_string(d) + " is outside the AMP frame of " +
                                  std::to_string(D_));
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  masked_ = std::move(indices);
}

void AmpLearner::apply_mask(float* x, int frames) const {
  if (masked_.empty()) return;
  for (int k = 0; k < frames; ++k)
    for (const int d : masked_) x[static_cast<std::ptrdiff_t>(k) * D_ + d] = 0.f;
}

void AmpLearner::fit_normalizer(ReferenceSource& refs, std::uint64_t seed) {
  std::vector<float> frames(static_cast<std::size_t>(4096) * D_);
  refs.sample_frames(4096, seed, frames.data());
  apply_mask(frames.data(), 4096);
  norm_.update(frames.data(), 4096);
}

void AmpLearner::use_difference_velocity(int q_offset, int qd_offset, int n, double dt) {
  if (q_offset < 0 || qd_offset < 0 || n <= 0 || q_offset + n > D_ || qd_offset + n > D_ || !(dt > 0))
    throw std::invalid_argument("amp.policy_joint_vel = difference: joint slices [" + std::to_string(q_offset) + ", +" +
                                std::to_string(n) + ") and [" + std::to_string(qd_offset) + ", +" + std::to_string(n) +
                                ") do not fit the AMP frame of " + std::to_string(D_) + " or dt " + std::to_string(dt) +
                                " is not positive");
  fd_q_ = q_offset;
  fd_qd_ = qd_offset;
  fd_n_ = n;
  fd_dt_ = dt;
  prev_q_.assign(static_cast<std::size_t>(N_) * n, 0.f);
}

void AmpLearner::difference_velocity(int env) {
  float* prev = prev_q_.data() + static_cast<std::size_t>(env) * fd_n_;
  const float inv_dt = static_cast<float>(1.0 / fd_dt_);
  for (int j = 0; j < fd_n_; ++j) {
    const float q = frame_[static_cast<std::size_t>(fd_q_ + j)];
    frame_[static_cast<std::size_t>(fd_qd_ + j)] = (q - prev[j]) * inv_dt;
    prev[j] = q;
  }
}

void AmpLearner::update_norm(const float* x, int n) {
  if (!reduce_) {
    norm_.update(x, n);
    return;
  }
  // Data parallel: every rank holds n samples; the job's moments come from the ranks' averaged
  // means and averaged Σx², so every rank folds in the same batch of n·ranks samples.
  const auto d = static_cast<std::size_t>(D_);
  std::vector<double> bm(d), bm2(d);
  norm_.batch_moments(x, n, bm.data(), bm2.data());
  std::vector<float> buf(2 * d);
  for (std::size_t i = 0; i < d; ++i) {
    buf[i] = static_cast<float>(bm[i]);
    buf[d + i] = static_cast<float>((bm2[i] + n * bm[i] * bm[i]) / n);  // mean of x²
  }
  reduce_(buf.data(), buf.size());
  const double total = static_cast<double>(n) * ranks_;
  for (std::size_t i = 0; i < d; ++i) {
    bm[i] = buf[i];
    bm2[i] = std::max(0.0, (static_cast<double>(buf[d + i]) - bm[i] * bm[i]) * total);
  }
  norm_.merge(total, bm.data(), bm2.data());
}

void AmpLearner::reset_env(int env, const float* frame) {
  std::copy(frame, frame + D_, frame_.begin());
  if (!all_finite(frame_.data(), frame_.size())) std::fill(frame_.begin(), frame_.end(), 0.f);
  if (fd_n_ > 0) {  // the first frame keeps its measured velocity; later ones are differences
    float* prev = prev_q_.data() + static_cast<std::size_t>(env) * fd_n_;
    for (int j = 0; j < fd_n_; ++j) prev[j] = frame_[static_cast<std::size_t>(fd_q_ + j)];
  }
  apply_mask(frame_.data(), 1);
  history_->reset(env, frame_.data());
}

void AmpLearner::push_frames(const StepResult& step) {
  for (int e = 0; e < N_; ++e) {
    const float* z = step.amp(e);
    std::copy(z, z + D_, frame_.begin());
    if (!all_finite(frame_.data(), frame_.size())) std::fill(frame_.begin(), frame_.end(), 0.f);
    if (fd_n_ > 0) difference_velocity(e);
    apply_mask(frame_.data(), 1);
    history_->push(e, frame_.data());
  }
}

void AmpLearner::discriminate(std::vector<float>& phi) {
  phi.assign(static_cast<std::size_t>(N_) * 3, 0.f);
  torch::NoGradGuard ng;
  for (int i = 0; i < 3; ++i) {
    const int H = horizon_[static_cast<std::size_t>(i)];
    if (H == 0) continue;
    window_.resize(static_cast<std::size_t>(N_) * H * D_);
    history_->gather(H, window_.data(), H * D_, N_);
    norm_.normalize(window_.data(), N_ * H);
    const auto out = disc_[static_cast<std::size_t>(i)]->forward(blob(window_.data(), N_, H * D_)).contiguous();
    const float* p = out.data_ptr<float>();
    for (int e = 0; e < N_; ++e) phi[static_cast<std::size_t>(3 * e + i)] = p[e];
  }
}

void AmpLearner::record(int env, double alpha) {
  replay_.push(history_->window(env, kMaxHorizon).data(), static_cast<float>(alpha));
}

void AmpLearner::draw_windows(ReferenceSource& refs, Rng& rng, int H, int count, std::vector<float>& ref,
                              std::vector<float>& pol, std::vector<float>& alpha, std::vector<int>& idx) const {
  ref.resize(static_cast<std::size_t>(count) * H * D_);
  pol.resize(static_cast<std::size_t>(count) * H * D_);
  alpha.resize(static_cast<std::size_t>(count));
  refs.sample(H, count, rng.next(), ref.data());
  apply_mask(ref.data(), count * H);
  replay_.sample_indices(rng, count, idx);
  for (int k = 0; k < count; ++k) {
    const int j = idx[static_cast<std::size_t>(k)];
    const float* src = replay_.window(j) + static_cast<std::size_t>(kMaxHorizon - H) * D_;
    std::copy(src, src + static_cast<std::ptrdiff_t>(H) * D_, pol.begin() + static_cast<std::ptrdiff_t>(k) * H * D_);
    alpha[static_cast<std::size_t>(k)] = replay_.alpha(j);
  }
}

std::array<std::vector<FeatureSeparation>, 3> AmpLearner::separation(ReferenceSource& refs, std::uint64_t seed,
                                                                       int count) const {
  std::array<std::vector<FeatureSeparation>, 3> out;
  if (replay_.size() == 0 || count <= 0) return out;
  Rng rng(seed);
  std::vector<int> idx;
  std::vector<float> ref, pol, alpha(static_cast<std::size_t>(count)), w(static_cast<std::size_t>(count));
  for (int i = 0; i < 3; ++i) {
    const int H = horizon_[static_cast<std::size_t>(i)];
    if (H == 0) continue;
    draw_windows(refs, rng, H, count, ref, pol, alpha, idx);
    unirelo::gated_policy_weights(alpha.data(), count, i, mode_, w.data());
    out[static_cast<std::size_t>(i)] = feature_separation(ref.data(), count, pol.data(), w.data(), count, H, D_);
  }
  return out;
}

DiscStats AmpLearner::update(ReferenceSource& refs, std::uint64_t seed, int& skipped) {
  Rng drng(seed);
  DiscStats out;
  out.fill(std::nan(""));
  if (replay_.size() == 0 || cfg_.updates == 0) return out;
  const int B = cfg_.batch;
  std::vector<int> idx;
  std::vector<float> ref, pol, alpha(static_cast<std::size_t>(B)), w(static_cast<std::size_t>(B));
  std::vector<float> g_ref(static_cast<std::size_t>(B)), g_pol(static_cast<std::size_t>(B));
  for (int i = 0; i < 3; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int H = horizon_[ui];
    if (H == 0) continue;
    double s_ref = 0, s_pol = 0, s_loss = 0, s_gp = 0, s_wphi = 0, s_w = 0;
    int ok = 0;
    for (int u = 0; u < cfg_.updates; ++u) {
      draw_windows(refs, drng, H, B, ref, pol, alpha, idx);
      unirelo::gated_policy_weights(alpha.data(), B, i, mode_, w.data());
      // amp.norm = joint: the input statistics follow both sides (fixed within this step).
      if (cfg_.norm == "joint") {
        update_norm(ref.data(), B * H);
        update_norm(pol.data(), B * H);
      }
      norm_.normalize(ref.data(), B * H);
      norm_.normalize(pol.data(), B * H);
      if (cfg_.input_noise > 0) {  // instance noise, from the update's own stream
        for (auto* v : {&ref, &pol})
          for (float& x : *v) x += static_cast<float>(cfg_.input_noise * rng_normal(drng));
      }
      auto x_ref = blob(ref.data(), B, H * D_).clone().requires_grad_(true);
      const bool gp_both = cfg_.gp_samples == "both";
      auto x_pol = blob(pol.data(), B, H * D_);
      if (gp_both) x_pol = x_pol.clone().requires_grad_(true);
      auto phi_ref = disc_[ui]->forward(x_ref).squeeze(1);
      auto phi_pol = disc_[ui]->forward(x_pol).squeeze(1);
      // ∇Φ at the reference inputs (the paper's penalty) and, with gp_samples = both, at the policy
      // inputs too; each side then carries half the weight, so the penalty's scale is unchanged.
      const float w_side = static_cast<float>(gp_both ? 0.5 * w_gp_ : w_gp_);
      auto grad_in = torch::autograd::grad({phi_ref.sum()}, {x_ref}, {}, /*retain_graph=*/true,
                                           /*create_graph=*/true)[0]
                         .contiguous();
      torch::Tensor grad_pol;
      if (gp_both)
        grad_pol = torch::autograd::grad({phi_pol.sum()}, {x_pol}, {}, /*retain_graph=*/true, /*create_graph=*/true)[0]
                       .contiguous();
      auto pr = phi_ref.detach().contiguous();
      auto pp = phi_pol.detach().contiguous();
      auto gi = grad_in.detach().contiguous();
      const auto l = unirelo::lsq_discriminator_loss(pr.data_ptr<float>(), B, pp.data_ptr<float>(), w.data(), B,
                                                     g_ref.data(), g_pol.data());
      std::vector<float> d_gp(static_cast<std::size_t>(B) * H * D_), d_gp_pol;
      float gp = unirelo::gradient_penalty(gi.data_ptr<float>(), B, H * D_, w_side, d_gp.data());
      if (gp_both) {
        d_gp_pol.resize(d_gp.size());
        auto gpi = grad_pol.detach().contiguous();
        gp += unirelo::gradient_penalty(gpi.data_ptr<float>(), B, H * D_, w_side, d_gp_pol.data());
      }
      const bool finite = std::isfinite(l.total) && std::isfinite(gp);
      if (!finite && !collective_) {
        ++skipped;
        continue;
      }
      opt_[ui]->zero_grad();
      if (finite) {
        // Surrogate whose gradient is the library's: Σ (∂L/∂Φ) Φ + Σ (∂L_gp/∂∇Φ) ∇Φ.
        auto surrogate = (blob(g_ref.data(), B, 1).squeeze(1) * phi_ref).sum() +
                         (blob(g_pol.data(), B, 1).squeeze(1) * phi_pol).sum() +
                         (blob(d_gp.data(), B, H * D_) * grad_in).sum();
        if (gp_both) surrogate = surrogate + (blob(d_gp_pol.data(), B, H * D_) * grad_pol).sum();
        // amp.output_weight_decay: Adam's L2 on the logit layer raised from weight_decay to it, as
        // a loss term ½ (λ_out − λ) ‖W_out‖² (the same gradient a parameter group would give).
        if (cfg_.output_weight_decay >= 0 && cfg_.output_weight_decay != cfg_.weight_decay)
          surrogate = surrogate + 0.5 * (cfg_.output_weight_decay - cfg_.weight_decay) *
                                      disc_[ui]->layers.back()->weight.pow(2).sum();
        surrogate.backward();
      } else {
        poison_gradients(disc_[ui]->parameters());
      }
      reduce_gradients(disc_[ui]->parameters(), reduce_);
      if (collective_) {
        bool ok_grads = true;
        for (const auto& p : disc_[ui]->parameters())
          if (p.grad().defined() && !torch::isfinite(p.grad()).all().item<bool>()) ok_grads = false;
        if (!ok_grads) {
          ++skipped;
          opt_[ui]->zero_grad();
          continue;
        }
      }
      opt_[ui]->step();
      s_ref += pr.mean().item<double>();
      s_pol += pp.mean().item<double>();
      for (int k = 0; k < B; ++k) {
        s_wphi += static_cast<double>(w[static_cast<std::size_t>(k)]) * pp.data_ptr<float>()[k];
        s_w += w[static_cast<std::size_t>(k)];
      }
      s_loss += l.total;
      s_gp += gp;
      ++ok;
    }
    if (ok > 0) {
      const std::size_t o = kDiscStats * ui;
      out[o + 0] = s_ref / ok;
      out[o + 1] = s_pol / ok;
      out[o + 2] = s_loss / ok;
      out[o + 3] = s_gp / ok;
      out[o + 4] = s_w > 0 ? s_wphi / s_w : std::nan("");
    }
  }
  return out;
}

void AmpLearner::share_over(int ranks) {
  ranks_ = std::max(1, ranks);
  if (ranks <= 1) return;
  cfg_.batch = std::max(1, cfg_.batch / ranks);
  cfg_.replay_capacity = std::max(1, cfg_.replay_capacity / ranks);
  replay_ = ReplayBuffer(cfg_.replay_capacity, kMaxHorizon * D_);
}

void AmpLearner::save(Sections& s, bool with_replay) const {
  for (int i = 0; i < 3; ++i) {
    if (horizon_[static_cast<std::size_t>(i)] == 0) continue;
    s["disc" + std::to_string(i)] = module_bytes(*disc_[static_cast<std::size_t>(i)]);
    s["disc_optimizer" + std::to_string(i)] = optim_bytes(*opt_[static_cast<std::size_t>(i)]);
  }
  ByteWriter n;
  norm_.save(n);
  s["amp_norm"] = n.take();
  if (with_replay) {  // a full checkpoint: the envs' windows too, for a bit-identical resume
    ByteWriter h;
    std::vector<float> hist(static_cast<std::size_t>(N_) * kMaxHorizon * D_);
    history_->gather(kMaxHorizon, hist.data(), kMaxHorizon * D_, N_);
    h.vec(hist);
    s["amp_history"] = h.take();
    ByteWriter rp;
    replay_.save(rp);
    s["replay"] = rp.take();
  }
}

void AmpLearner::load(const Sections& s, const std::string& path, bool with_history) {
  try {
    for (int i = 0; i < 3; ++i) {
      if (horizon_[static_cast<std::size_t>(i)] == 0) continue;
      module_load(*disc_[static_cast<std::size_t>(i)], section(s, "disc" + std::to_string(i), path));
      optim_load(*opt_[static_cast<std::size_t>(i)], section(s, "disc_optimizer" + std::to_string(i), path));
    }
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path + ": discriminator state does not load: " + e.what_without_backtrace());
  }
  ByteReader rn(section(s, "amp_norm", path), "checkpoint " + path + " section 'amp_norm'");
  norm_.load(rn, D_);
  if (with_history && s.count("amp_history")) {  // lean checkpoints have none
    ByteReader rh(section(s, "amp_history", path), "checkpoint " + path + " section 'amp_history'");
    const auto hist = rh.vec<float>();
    if (!rh.done() || hist.size() != static_cast<std::size_t>(N_) * kMaxHorizon * D_)
      rh.fail("history does not match num_envs " + std::to_string(N_));
    for (int e = 0; e < N_; ++e) {
      const float* w0 = hist.data() + static_cast<std::size_t>(e) * kMaxHorizon * D_;
      history_->reset(e, w0);
      for (int k = 1; k < kMaxHorizon; ++k) history_->push(e, w0 + static_cast<std::size_t>(k) * D_);
    }
  }
  replay_ = ReplayBuffer(cfg_.replay_capacity, kMaxHorizon * D_);
  const auto it = s.find("replay");
  int saved_capacity = -1;  // the section starts with the buffer's capacity
  if (it != s.end() && it->second.size() >= sizeof(int)) std::memcpy(&saved_capacity, it->second.data(), sizeof(int));
  if (it != s.end()) replay_capacity_consistent(it->second, saved_capacity, path);
  const bool same_capacity = saved_capacity == cfg_.replay_capacity;
  if (it != s.end() && !same_capacity)
    std::fprintf(stderr, "[unirelo] note: checkpoint %s: its replay buffer holds %d windows, this run's holds %d: the "
                         "replay buffer starts empty\n", path.c_str(), saved_capacity, cfg_.replay_capacity);
  if (it != s.end() && same_capacity) {
    ByteReader rr(it->second, "checkpoint " + path + " section 'replay'");
    replay_.load(rr);
  }
}

void AmpLearner::append_parameters(std::vector<float>& out) const {
  for (int i = 0; i < 3; ++i) {
    if (horizon_[static_cast<std::size_t>(i)] == 0) continue;
    for (const auto& p : disc_[static_cast<std::size_t>(i)]->parameters()) {
      auto c = p.detach().contiguous();
      out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
  }
}

}  // namespace trainer
