// episodes.cpp — the runner's episode room (see episodes.hpp): starting an episode, the per-step
// bookkeeping that decides which episodes end and how, the time-out bootstrap, and the outcomes
// that finished episodes report to the shared learning state.
#include <torch/torch.h>


#include "runner.hpp"

namespace trainer {

void Trainer::Impl::start_episode(int e, const EpisodeStart& s) {
  const auto& res = env->reset(e, s.request);
  reward->reset_env(e, res);
  reward->set_walking(e, starts->walks(s.kind));
  amp->reset_env(e, res.amp(e));
  auto& ep = episodes[static_cast<std::size_t>(e)];
  ep = Episode{};
  ep.start = s;
  tracker[static_cast<std::size_t>(e)].reset();
}

std::vector<int> Trainer::Impl::advance_episodes(std::size_t off) {
  const auto& res = env->result();
  std::vector<int> timed_out;
  for (int e = 0; e < num_envs; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    auto& ep = episodes[ue];
    ep.ret += rew_buf[ue];
    ep.len += 1;
    const auto& s = res.sig(e);
    unirelo::TrialSample<double> ts;
    ts.h = s.h;
    ts.o = s.o;
    tracker[ue].step(ts);
    ep.ho.push_back(s.h);
    ep.ho.push_back(s.o);
    const bool blew = res.blew_up[ue] != 0, bad = bad_buf[ue] != 0;
    // A fall from upright: a termination under env.fall_termination (no bootstrap); otherwise a
    // fallen standing start may end as a truncation (EnvConfig::standing_fall_reset).
    const bool fell = fallen(s.h, s.o) && (ep.start.kind == StartKind::kStanding || tracker[ue].stood());
    const bool terminated = cfg.env.fall_termination && fell;
    const bool cut = !cfg.env.fall_termination && cfg.env.standing_fall_reset && fell &&
                     ep.start.kind == StartKind::kStanding;
    const bool timeout = !terminated && (ep.len >= max_episode_steps || cut);
    storage.dones[off + ue] = (blew || bad || timeout || terminated) ? 1 : 0;
    if (timeout && !blew && !bad) timed_out.push_back(e);
  }
  return timed_out;
}

void Trainer::Impl::bootstrap_timeouts(const std::vector<int>& timed_out, std::size_t off) {
  // r += γ V(s_T) on the post-step observation (before the reset)
  if (timed_out.empty()) return;
  const auto& res = env->result();
  const int dim = privileged ? critic_dim : obs_dim;
  std::vector<float> tob(timed_out.size() * static_cast<std::size_t>(dim));
  for (std::size_t k = 0; k < timed_out.size(); ++k) {
    const float* col = privileged ? res.critic(timed_out[k]) : res.actor(timed_out[k]);
    std::copy(col, col + dim, tob.begin() + static_cast<std::ptrdiff_t>(k * dim));
  }
  if (!all_finite(tob.data(), tob.size())) return;
  (privileged ? critic_norm : obs_norm).normalize(tob.data(), static_cast<int>(timed_out.size()));
  torch::NoGradGuard ng;
  auto v = ac->critic->forward(blob(tob.data(), static_cast<std::int64_t>(timed_out.size()), dim)).contiguous();
  for (std::size_t k = 0; k < timed_out.size(); ++k)
    storage.rewards[off + static_cast<std::size_t>(timed_out[k])] += static_cast<float>(cfg.ppo.gamma * v.data_ptr<float>()[k]);
}

EpisodeOutcome Trainer::Impl::outcome_of(int e) const {
  const auto ue = static_cast<std::size_t>(e);
  const auto& ep = episodes[ue];
  EpisodeOutcome o;
  o.start = ep.start;
  o.stood = tracker[ue].stood();
  o.kept_up = o.stood && !tracker[ue].fell();
  o.ret = ep.ret;
  o.len = ep.len;
  if (ep.start.kind == StartKind::kStanding) o.upright_s = EpisodeLog::upright_seconds(ep.ho, env->control_dt());
  return o;
}

void Trainer::Impl::finish_episodes(std::size_t off, RolloutSums& sums) {
  // Serial: each finished episode updates the shared learning state at once, then its env
  // restarts. Data parallel: the outcome waits for the iteration's merge (sync.cpp) and the env
  // restarts from the learning state of the iteration's start, the same on every rank.
  const auto& res = env->result();
  for (int e = 0; e < num_envs; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    if (!storage.dones[off + ue]) continue;
    if (!res.blew_up[ue]) {
      if (dp)
        pending_outcomes.push_back(outcome_of(e));
      else
        apply_outcome(outcome_of(e), sums);
    }
    restart(e);
  }
}

void Trainer::Impl::apply_outcome(const EpisodeOutcome& o, RolloutSums& sums) {
  starts->report(o.start, o.stood, o.kept_up, o.ret, o.len);
  // The pull is for rising from lying: only fallen-template starts decide when it shrinks
  // (clip starts near standing succeed without it and would switch it off too early).
  if (o.start.kind == StartKind::kTemplate) assist.report(o.kept_up);
  log.push(starts->label(o.start), o.ret, o.len, o.stood, o.kept_up);
  if (o.start.kind == StartKind::kStanding) log.push_upright_seconds(o.upright_s);
  ++sums.finished;
  sums.finished_success += o.stood ? 1 : 0;
}

}  // namespace trainer
