// sync.cpp — the runner's data-parallel room (docs/scaling.md): joining a communicator, the
// once-per-iteration merges of what every rank must hold identically (observation-normalizer
// moments, finished-episode outcomes, the log row's figures), and the check that the ranks agree.
// A single process never enters this file's merges (dp is false): the serial trainer is unchanged.
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstring>

#include "runner.hpp"

namespace trainer {
namespace {

/// Per dimension n·mean and M2 + n·mean² of `norm`'s samples into buf[at..at+2d): summed over
/// ranks, these make the pooled moments (n itself is buf[0]).
void pack_moments(const RunningNorm& norm, std::vector<double>& buf, std::size_t at) {
  const int d = norm.dim();
  const double n = norm.count();
  for (int i = 0; i < d; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double m = norm.mean(i);
    buf[at + ui] = n * m;
    buf[at + static_cast<std::size_t>(d) + ui] = norm.var(i) * n + n * m * m;
  }
}

/// The pooled moments of buf (after the sum) merged into `norm` (Chan's formula).
void unpack_moments(RunningNorm& norm, const std::vector<double>& buf, std::size_t at) {
  const int d = norm.dim();
  const double total = buf[0];
  std::vector<double> bm(static_cast<std::size_t>(d)), bm2(static_cast<std::size_t>(d));
  for (int i = 0; i < d; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    bm[ui] = buf[at + ui] / total;
    bm2[ui] = std::max(0.0, buf[at + static_cast<std::size_t>(d) + ui] - total * bm[ui] * bm[ui]);
  }
  norm.merge(total, bm.data(), bm2.data());
}

}  // namespace

void Trainer::Impl::merge_norms() {
  const int d1 = obs_dim, d2 = privileged ? critic_dim : 0;
  std::vector<double> buf(1 + 2 * static_cast<std::size_t>(d1 + d2));
  buf[0] = pending_obs.count();
  pack_moments(pending_obs, buf, 1);
  if (d2 > 0) pack_moments(pending_critic, buf, 1 + 2 * static_cast<std::size_t>(d1));
  comm->sum(buf.data(), buf.size(), 0);
  if (buf[0] > 0) {
    unpack_moments(obs_norm, buf, 1);
    if (d2 > 0) unpack_moments(critic_norm, buf, 1 + 2 * static_cast<std::size_t>(d1));
  }
  pending_obs = RunningNorm(d1);
  pending_critic = RunningNorm(d2);
}

std::vector<EpisodeOutcome> Trainer::Impl::merge_outcomes(const std::vector<EpisodeOutcome>& mine) {
  ByteWriter w;
  w.pod(static_cast<int>(mine.size()));
  for (const auto& o : mine) {
    w.pod(static_cast<int>(o.start.kind));
    w.pod(o.start.cell.template_index);
    w.pod(o.start.cell.terrain_index);
    w.pod(o.start.request.template_index);
    w.pod(static_cast<std::uint8_t>((o.stood ? 1 : 0) | (o.kept_up ? 2 : 0)));
    w.pod(o.ret);
    w.pod(o.len);
    w.pod(o.upright_s);
  }
  std::vector<EpisodeOutcome> all;
  const auto parts = comm->gather_all(w.take(), 0);
  for (std::size_t r = 0; r < parts.size(); ++r) {
    ByteReader rd(parts[r], "episode outcomes of rank " + std::to_string(r));
    const int n = rd.pod<int>();
    for (int k = 0; k < n; ++k) {
      EpisodeOutcome o;
      o.start.kind = static_cast<StartKind>(rd.pod<int>());
      o.start.cell.template_index = rd.pod<int>();
      o.start.cell.terrain_index = rd.pod<int>();
      o.start.request.template_index = rd.pod<int>();
      const auto flags = rd.pod<std::uint8_t>();
      o.stood = (flags & 1) != 0;
      o.kept_up = (flags & 2) != 0;
      o.ret = rd.pod<double>();
      o.len = rd.pod<int>();
      o.upright_s = rd.pod<double>();
      all.push_back(o);
    }
  }
  return all;
}

void Trainer::Impl::sync_rollout(RolloutSums& sums) {
  merge_norms();
  for (const auto& o : merge_outcomes(pending_outcomes)) apply_outcome(o, sums);
  pending_outcomes.clear();
}

void Trainer::Impl::merge_row_figures(RowFigures& f) {
  // job-wide figures: sums over ranks, per-rank means averaged (NaN entries skipped)
  auto& s = f.sums;
  std::vector<double> sums = {s.reward, s.alpha, s.gates[0], s.gates[1], s.gates[2],
                              static_cast<double>(f.blowups), static_cast<double>(f.nonfinite)};
  sums.insert(sums.end(), s.terms.begin(), s.terms.end());
  sums.insert(sums.end(), {s.walk_err, s.walk_cmd, s.walk_along});
  for (std::size_t k = 0; k < 4; ++k) sums.push_back(f.ppo[k]);
  for (double d : f.disc) {
    sums.push_back(std::isfinite(d) ? d : 0.0);
    sums.push_back(std::isfinite(d) ? 1.0 : 0.0);
  }
  comm->sum(sums.data(), sums.size(), 0);
  std::size_t at = 0;
  s.reward = sums[at++];
  s.alpha = sums[at++];
  for (auto& g : s.gates) g = sums[at++];
  f.blowups = std::lround(sums[at++]);
  f.nonfinite = std::lround(sums[at++]);
  for (auto& t : s.terms) t = sums[at++];
  s.walk_err = sums[at++];
  s.walk_cmd = sums[at++];
  s.walk_along = sums[at++];
  for (std::size_t k = 0; k < 4; ++k) f.ppo[k] = sums[at++] / ranks;
  for (auto& d : f.disc) {
    const double v = sums[at++], c = sums[at++];
    d = c > 0 ? v / c : std::nan("");
  }
  nonfinite_logged = f.nonfinite;
  blowups_logged = f.blowups;
}

void Trainer::set_comm(Comm* comm) {
  auto& m = *impl_;
  if (comm == nullptr || comm->size() <= 1) return;
  UNIRELO_THROW_UNLESS(m.iter == 0 && !m.dp, "set_comm: call once, before the first iteration");
  m.comm = comm;
  m.dp = true;
  m.rank = comm->rank();
  m.ranks = comm->size();
  m.pending_obs = RunningNorm(m.obs_dim);
  m.pending_critic = RunningNorm(m.privileged ? m.critic_dim : 0);
  const float inv = 1.0f / static_cast<float>(m.ranks);
  // One all-reduce per network and minibatch on its flat gradient buffer, then the mean.
  auto* counter = &m.gradient_collectives;
  auto averager = [comm, inv, counter](int channel) {
    return [comm, inv, channel, counter](float* g, std::size_t n) {
      comm->sum(g, n, channel);
      counter->fetch_add(1, std::memory_order_relaxed);
      for (std::size_t i = 0; i < n; ++i) g[i] *= inv;
    };
  };
  m.ppo->set_gradient_reducer(averager(0));
  m.amp->set_gradient_reducer(averager(1), /*collective=*/true);
  m.amp->share_over(m.ranks);
  m.ppo->share_kl_with_gradients();
  if (m.rank > 0) {  // own episode stream (rank 0 keeps the serial one); the AMP normalizer was fitted before
    const auto st = m.rng.state();
    m.rng = Rng(rank_seed(st[0] ^ st[1] ^ st[2] ^ st[3], m.rank));
    for (int e = 0; e < m.num_envs; ++e) m.restart(e);
  }
}

std::uint64_t Trainer::gradient_collectives() const { return impl_->gradient_collectives.load(); }

std::uint64_t Trainer::Impl::learning_state_hash() const {
  ByteWriter w;
  const auto& ps = ac->parameters();
  for (const auto& p : ps) {
    auto c = p.detach().contiguous();
    w.vec(std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel()));
  }
  std::vector<float> disc;
  amp->append_parameters(disc);
  w.vec(disc);
  obs_norm.save(w);
  critic_norm.save(w);
  w.pod(ppo->lr());
  w.str(starts->save());
  assist.save(w);
  log.save(w);
  w.pod(iter);
  w.pod(steps);
  const std::string& b = w.bytes();
  return fnv1a64(b.data(), b.size());
}

namespace {
/// The sections that belong to one process (its envs, episodes, streams and AMP windows).
constexpr const char* kLocalSections[] = {"state", "reward_state", "env_state_valid", "env_state", "amp_history",
                                          "replay"};
}  // namespace

std::string Trainer::Impl::local_sections() const {
  Sections amp_s;
  amp->save(amp_s, cfg.run.checkpoint_replay);
  Sections t;
  t["state"] = state_bytes();
  t["reward_state"] = reward->save_state();
  std::string env_state;
  t["env_state_valid"] = env->save_state(&env_state) ? "1" : "0";
  t["env_state"] = env_state;
  for (const char* k : {"amp_history", "replay"})
    if (amp_s.count(k)) t[k] = amp_s.at(k);
  ByteWriter w;
  w.pod(static_cast<int>(t.size()));
  for (const auto& [name, bytes] : t) {
    w.str(name);
    w.str(bytes);
  }
  return w.take();
}

void Trainer::Impl::add_peer_sections(Sections& s) const {
  if (peer_sections_iter != iter) return;  // not gathered for this iteration: rank 0's only
  for (std::size_t r = 1; r < peer_sections.size(); ++r) s["rank" + std::to_string(r)] = peer_sections[r];
}

Sections Trainer::Impl::own_view(Sections s, const std::string& path) {
  own_local = false;
  const auto it = s.find("rank" + std::to_string(rank));
  const auto par = s.find("parallel");
  if (!dp || rank == 0 || it == s.end() || par == s.end()) return s;
  ByteReader pr(par->second, "checkpoint " + path + " section 'parallel'");
  const int writer_ranks = pr.pod<int>(), writer_envs = pr.pod<int>();
  if (writer_ranks != ranks || writer_envs != num_envs) return s;
  ByteReader r(it->second, "checkpoint " + path + " section '" + it->first + "'");
  const int n = r.pod<int>();
  for (int k = 0; k < n; ++k) {
    const std::string name = r.str();
    if (std::find(std::begin(kLocalSections), std::end(kLocalSections), name) == std::end(kLocalSections))
      r.fail("unknown per-rank section '" + name + "'");
    s[name] = r.str();
  }
  if (!r.done()) r.fail("trailing bytes");
  own_local = true;
  return s;
}

void Trainer::verify_ranks_agree() {
  auto& m = *impl_;
  if (!m.dp) return;
  // One gather: every rank's learning-state hash, and (ranks > 0) its per-process sections, which
  // rank 0 keeps for the checkpoint it writes next.
  const std::uint64_t h = m.learning_state_hash();
  std::string mine(sizeof h, '\0');
  std::memcpy(mine.data(), &h, sizeof h);
  if (m.rank > 0) mine += m.local_sections();
  const auto all = m.comm->gather_all(mine, 0);
  std::string differ;
  for (std::size_t r = 1; r < all.size(); ++r)
    if (all[r].compare(0, sizeof h, all[0], 0, sizeof h) != 0) differ += " " + std::to_string(r);
  if (!differ.empty())
    throw CollectiveError("data-parallel ranks diverged at iteration " + std::to_string(m.iter) +
                          ": the learning state of rank(s)" + differ + " differs from rank 0's");
  if (m.rank != 0) return;
  m.peer_sections.assign(all.size(), std::string());
  for (std::size_t r = 1; r < all.size(); ++r) m.peer_sections[r] = all[r].substr(sizeof h);
  m.peer_sections_iter = m.iter;
}

}  // namespace trainer
