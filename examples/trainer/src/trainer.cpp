// trainer.cpp — the runner's loop: PPO with a Gaussian MLP policy and three gated least-squares
// AMP discriminators (Sec. III-B, Eq. 1–5), TPP episode starts (Sec. III-D), NaN guards. One
// iteration reads rollout → rewards → update → log; the rooms it calls are rollout_storage, ppo,
// amp, start_policy, assist and episode_log. trainer_io.cpp writes and reads checkpoints.
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <thread>

#include "runner.hpp"
#include "unirelo/gates.hpp"

namespace trainer {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

unirelo::GateMode gate_mode_of(Variant v) {
  switch (v) {
    case Variant::kHardGated: return unirelo::GateMode::kHard;
    case Variant::kSingleScale: return unirelo::GateMode::kSingle;
    default: return unirelo::GateMode::kContinuous;
  }
}

/// Copies column e (dim floats) of src into dst, or zeros when it is not finite.
bool copy_finite(const float* src, float* dst, int dim) {
  const bool ok = all_finite(src, static_cast<std::size_t>(dim));
  if (ok)
    std::copy(src, src + dim, dst);
  else
    std::fill(dst, dst + dim, 0.f);
  return ok;
}

}  // namespace

void Trainer::Impl::warn(const std::string& what) {
  ++nonfinite;
  if (nonfinite <= 20 || nonfinite % 1000 == 0)
    std::fprintf(stderr, "\n[unirelo] warning%s: %s (non-finite event %ld)\n",
                 dp ? (" (rank " + std::to_string(rank) + ")").c_str() : "", what.c_str(), nonfinite);
}

void Trainer::Impl::init() {
  num_envs = env->num_envs();
  obs_dim = env->obs_dim();
  privileged = cfg.policy.privileged_critic && env->critic_obs_dim() != obs_dim;
  critic_dim = privileged ? env->critic_obs_dim() : obs_dim;
  action_dim = env->action_dim();
  amp_dim = env->amp_dim();
  steps_per_env = cfg.run.steps_per_env;
  UNIRELO_THROW_UNLESS(refs->amp_dim() == amp_dim, "reference AMP dim", refs->amp_dim(), "!= env AMP dim", amp_dim);
  mode = gate_mode_of(cfg.variant);
  terms = reward->term_names();
  max_episode_steps = std::max(1, static_cast<int>(std::lround(cfg.env.episode_seconds / env->control_dt())));
  const unirelo::AmpParams<double> amp_defaults;
  rho = cfg.amp.rho >= 0 ? cfg.amp.rho : amp_defaults.rho;

  torch::set_num_threads(cfg.run.threads);
  limit_blas_threads(cfg.run.threads);
  torch::manual_seed(cfg.run.seed);
  ac = ActorCritic(obs_dim, critic_dim, action_dim, cfg.policy);  // weights first, then the discriminators'
  ppo = std::make_unique<PpoUpdate>(ac, cfg.ppo);
  ppo->warn = [this](const std::string& w) { warn(w); };
  amp = std::make_unique<AmpLearner>(num_envs, amp_dim, mode, cfg.amp,
                                     cfg.amp.gp_weight >= 0 ? cfg.amp.gp_weight : amp_defaults.w_gp);
  if (cfg.amp.policy_joint_vel == "difference") {
    // The G1's AMP frame (motion/amp_obs.hpp): 29 joint positions at 0, their velocities at 29.
    if (amp_dim != 83)
      throw std::runtime_error("amp.policy_joint_vel = difference needs the G1's 83-dim AMP frame (this env's is " +
                               std::to_string(amp_dim) + ")");
    amp->use_difference_velocity(0, 29, 29, env->control_dt());
  }
  obs_norm = RunningNorm(obs_dim);
  critic_norm = RunningNorm(privileged ? critic_dim : 0);
  starts = std::make_unique<StartPolicy>(cfg, *env);
  assist = AssistSchedule(cfg.assist);
  rng = Rng(cfg.run.seed * unirelo::kSplitMix64Gamma + 17);
  storage = RolloutStorage(steps_per_env, num_envs, obs_dim, privileged ? critic_dim : 0, action_dim);
  episodes.assign(static_cast<std::size_t>(num_envs), Episode{});
  tracker.clear();
  for (int e = 0; e < num_envs; ++e) tracker.emplace_back(env->control_dt());
  const auto N = static_cast<std::size_t>(num_envs);
  obs_buf.resize(N * obs_dim);
  critic_buf.resize(privileged ? N * critic_dim : 0);
  act_buf.resize(N * action_dim);
  mu_buf.resize(N * action_dim);
  val_buf.resize(N);
  logp_buf.resize(N);
  rew_buf.resize(N);
  alpha_buf.resize(N);
  bad_buf.resize(N);
  wrench_buf.resize(N);
  amp->fit_normalizer(*refs, rng.next());  // fixed afterwards: Φ sees a stable input map
  build_columns();
  for (int e = 0; e < num_envs; ++e) restart(e);
}

void Trainer::Impl::build_columns() {
  columns = {"iteration", "env_steps", "wall_s", "steps_per_s", "mean_return", "mean_episode_length",
             "mean_step_reward", "mean_alpha", "standing_upright_s"};
  for (const auto& t : terms) columns.push_back("r_" + t);
  for (const char* b : {"frame", "seq", "gait"})
    for (const char* k : {"_ref", "_pol", "_loss", "_gp", "_pol_gated"}) columns.push_back(std::string("d_") + b + k);
  for (const char* b : {"frame", "seq", "gait"}) columns.push_back(std::string("gate_") + b);
  for (const char* c : {"loss_policy", "loss_value", "entropy", "kl", "lr", "action_std", "tpp_success_rate",
                        "tpp_episodes", "tpp_max_prob", "tpp_mean_plasticity", "blowups", "nonfinite", "t_sim",
                        "t_inference", "t_ppo", "t_disc"})
    columns.push_back(c);
  for (const auto& l : starts->labels()) columns.push_back("success_" + l);
  columns.push_back("start_phase_min");
  columns.push_back("assist_scale");
}

void Trainer::Impl::start_episode(int e, const EpisodeStart& s) {
  const auto& res = env->reset(e, s.request);
  reward->reset_env(e);
  amp->reset_env(e, res.amp(e));
  auto& ep = episodes[static_cast<std::size_t>(e)];
  ep = Episode{};
  ep.start = s;
  tracker[static_cast<std::size_t>(e)].reset();
}

void Trainer::Impl::observe(bool update_norm) {
  for (int e = 0; e < num_envs; ++e) {
    const auto& res = env->result();
    const bool ok = all_finite(res.actor(e), static_cast<std::size_t>(obs_dim)) &&
                    (!privileged || all_finite(res.critic(e), static_cast<std::size_t>(critic_dim)));
    if (!ok) {
      warn("non-finite observation in env " + std::to_string(e) + ": env reset");
      restart(e);
    }
    copy_finite(env->result().actor(e), obs_buf.data() + static_cast<std::size_t>(e) * obs_dim, obs_dim);
    if (privileged)
      copy_finite(env->result().critic(e), critic_buf.data() + static_cast<std::size_t>(e) * critic_dim, critic_dim);
  }
  if (update_norm && dp) update_norms_merged();
  if (update_norm && !dp) obs_norm.update(obs_buf.data(), num_envs);
  obs_norm.normalize(obs_buf.data(), num_envs);
  if (privileged) {
    if (update_norm && !dp) critic_norm.update(critic_buf.data(), num_envs);
    critic_norm.normalize(critic_buf.data(), num_envs);
  }
}

void Trainer::Impl::update_norms_merged() {
  // Per rank: n, n·mean, M2 + n·mean² per dimension (the sums that make the pooled moments).
  const int d1 = obs_dim, d2 = privileged ? critic_dim : 0;
  const double n = num_envs;
  std::vector<double> buf(1 + 2 * static_cast<std::size_t>(d1 + d2)), bm, bm2;
  buf[0] = n;
  auto pack = [&](const RunningNorm& norm, const float* x, int d, std::size_t at) {
    bm.resize(static_cast<std::size_t>(d));
    bm2.resize(static_cast<std::size_t>(d));
    norm.batch_moments(x, num_envs, bm.data(), bm2.data());
    for (int i = 0; i < d; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      buf[at + ui] = n * bm[ui];
      buf[at + static_cast<std::size_t>(d) + ui] = bm2[ui] + n * bm[ui] * bm[ui];
    }
  };
  auto unpack = [&](RunningNorm& norm, int d, std::size_t at) {
    const double total = buf[0];
    bm.resize(static_cast<std::size_t>(d));
    bm2.resize(static_cast<std::size_t>(d));
    for (int i = 0; i < d; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      bm[ui] = buf[at + ui] / total;
      bm2[ui] = std::max(0.0, buf[at + static_cast<std::size_t>(d) + ui] - total * bm[ui] * bm[ui]);
    }
    norm.merge(total, bm.data(), bm2.data());
  };
  pack(obs_norm, obs_buf.data(), d1, 1);
  if (d2 > 0) pack(critic_norm, critic_buf.data(), d2, 1 + 2 * static_cast<std::size_t>(d1));
  comm->sum(buf.data(), buf.size(), 0);
  unpack(obs_norm, d1, 1);
  if (d2 > 0) unpack(critic_norm, d2, 1 + 2 * static_cast<std::size_t>(d1));
}

void Trainer::Impl::apply_outcome(const EpisodeOutcome& o, int& finished, double& finished_success) {
  starts->report(o.start, o.stood, o.kept_up, o.ret);
  // The pull is for rising from lying: only fallen-template starts decide when it shrinks
  // (clip starts near standing succeed without it and would switch it off too early).
  if (o.start.kind == StartKind::kTemplate) assist.report(o.kept_up);
  log.push(starts->label(o.start), o.ret, o.len, o.stood, o.kept_up);
  if (o.start.kind == StartKind::kStanding) log.push_upright_seconds(o.upright_s);
  ++finished;
  finished_success += o.stood ? 1 : 0;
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

void Trainer::Impl::merge_row_sums(std::vector<double>& sums) { comm->sum(sums.data(), sums.size(), 0); }

void Trainer::Impl::act_and_step(bool training, Rng* noise, int step_index) {
  const int N = num_envs, A = action_dim;
  observe(training);
  {
    torch::NoGradGuard ng;
    auto mu = ac->actor->forward(blob(obs_buf.data(), N, obs_dim)).contiguous();
    const float* pm = mu.data_ptr<float>();
    std::copy(pm, pm + static_cast<std::ptrdiff_t>(N) * A, mu_buf.begin());
    auto log_std = ac->log_std.contiguous();
    const float* ls = log_std.data_ptr<float>();
    if (training) {
      auto v = ac->critic->forward(privileged ? blob(critic_buf.data(), N, critic_dim) : blob(obs_buf.data(), N, obs_dim))
                   .contiguous();
      double sum_log_std = 0;
      for (int a = 0; a < A; ++a) sum_log_std += ls[a];
      const double c = -0.5 * A * std::log(2.0 * M_PI) - sum_log_std;
      for (int e = 0; e < N; ++e) {
        double sq = 0;
        for (int a = 0; a < A; ++a) {
          const std::size_t k = static_cast<std::size_t>(e) * A + a;
          const double z = rng_normal(rng);
          sq += z * z;
          act_buf[k] = static_cast<float>(pm[k] + std::exp(static_cast<double>(ls[a])) * z);
        }
        logp_buf[static_cast<std::size_t>(e)] = static_cast<float>(c - 0.5 * sq);
        val_buf[static_cast<std::size_t>(e)] = v.data_ptr<float>()[e];
      }
    } else {
      std::copy(mu_buf.begin(), mu_buf.end(), act_buf.begin());
      if (noise)
        for (int e = 0; e < N; ++e)
          for (int a = 0; a < A; ++a)
            act_buf[static_cast<std::size_t>(e) * A + a] += static_cast<float>(std::exp(static_cast<double>(ls[a])) * rng_normal(*noise));
    }
  }
  // HoST's assist (training only): a vertical pull on the torso of every non-standing start.
  const bool assisted = training && assist.active();
  if (assisted)
    for (int e = 0; e < N; ++e)
      wrench_buf[static_cast<std::size_t>(e)] = episodes[static_cast<std::size_t>(e)].start.kind == StartKind::kStanding
                                                    ? Wrench{}
                                                    : assist.wrench(env->result().sig(e).h);
  const auto t_step = Clock::now();
  const auto& res = env->step(act_buf.data(), assisted ? wrench_buf.data() : nullptr);
  sim_seconds += seconds_since(t_step);
  reward->evaluate(res);
  amp->push_frames(res);
  amp->discriminate(phi_buf);
  reward->apply_style(phi_buf.data());
  for (int e = 0; e < N; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    double r = reward->total(e), a = reward->alpha(e);
    // A blown-up env was reset inside step(): its signals are the fresh start pose's, so the reward
    // computed from them belongs to no action. The step that blew up earns nothing (and ends).
    if (res.blew_up[ue]) r = a = 0;
    bad_buf[ue] = !std::isfinite(r) || !std::isfinite(a);
    if (bad_buf[ue]) {
      if (training) warn("non-finite reward/alpha in env " + std::to_string(e) + ": zeroed, env reset");
      r = std::isfinite(r) ? r : 0;
      a = std::isfinite(a) ? a : 0;
      if (training) r = a = 0;
    }
    rew_buf[ue] = r;
    alpha_buf[ue] = a;
  }
  if (observer)
    observer(StepView{training, step_index, &res, act_buf.data(), assisted ? wrench_buf.data() : nullptr,
                      rew_buf.data(), alpha_buf.data(), reward.get()});
}

std::vector<double> Trainer::Impl::iterate() {
  const auto t_iter = Clock::now();
  const double sim_before = sim_seconds;
  double t_inf = 0;
  const int N = num_envs, T = steps_per_env;
  std::vector<double> term_sum(terms.size(), 0.0);
  double alpha_sum = 0, reward_sum = 0;
  std::array<double, 3> gate_sum{0, 0, 0};
  int finished = 0;
  double finished_success = 0;
  ac->eval();
  for (int t = 0; t < T; ++t) {
    const auto t0 = Clock::now();
    act_and_step(true, nullptr, t);
    t_inf += seconds_since(t0);
    const auto& res = env->result();
    const std::size_t off = storage.at(t, 0);
    std::copy(obs_buf.begin(), obs_buf.end(), storage.actor_obs.begin() + static_cast<std::ptrdiff_t>(off * obs_dim));
    if (privileged)
      std::copy(critic_buf.begin(), critic_buf.end(), storage.critic_obs.begin() + static_cast<std::ptrdiff_t>(off * critic_dim));
    std::copy(act_buf.begin(), act_buf.end(), storage.actions.begin() + static_cast<std::ptrdiff_t>(off * action_dim));
    std::copy(mu_buf.begin(), mu_buf.end(), storage.means.begin() + static_cast<std::ptrdiff_t>(off * action_dim));
    std::vector<int> timed_out;
    for (int e = 0; e < N; ++e) {
      const auto ue = static_cast<std::size_t>(e);
      auto& ep = episodes[ue];
      const double r = rew_buf[ue], alpha = alpha_buf[ue];
      alpha_sum += alpha;
      reward_sum += r;
      const auto g = unirelo::gate_weights(alpha, mode);
      for (int i = 0; i < 3; ++i) gate_sum[static_cast<std::size_t>(i)] += g[i];
      for (std::size_t k = 0; k < terms.size() && !res.blew_up[ue]; ++k) {
        const double v = reward->term(e, static_cast<int>(k));
        if (std::isfinite(v)) term_sum[k] += v;
      }
      amp->record(e, alpha);
      storage.log_probs[off + ue] = logp_buf[ue];
      storage.values[off + ue] = val_buf[ue];
      storage.rewards[off + ue] = static_cast<float>(r * cfg.ppo.reward_scale);
      ep.ret += r;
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
    // time-out bootstrap: r += γ V(s_T) on the post-step observation (before the reset)
    if (!timed_out.empty()) {
      const auto t0b = Clock::now();
      const int dim = privileged ? critic_dim : obs_dim;
      std::vector<float> tob(timed_out.size() * static_cast<std::size_t>(dim));
      for (std::size_t k = 0; k < timed_out.size(); ++k) {
        const float* col = privileged ? res.critic(timed_out[k]) : res.actor(timed_out[k]);
        std::copy(col, col + dim, tob.begin() + static_cast<std::ptrdiff_t>(k * dim));
      }
      if (all_finite(tob.data(), tob.size())) {
        (privileged ? critic_norm : obs_norm).normalize(tob.data(), static_cast<int>(timed_out.size()));
        torch::NoGradGuard ng;
        auto v = ac->critic->forward(blob(tob.data(), static_cast<std::int64_t>(timed_out.size()), dim)).contiguous();
        for (std::size_t k = 0; k < timed_out.size(); ++k)
          storage.rewards[off + static_cast<std::size_t>(timed_out[k])] += static_cast<float>(cfg.ppo.gamma * v.data_ptr<float>()[k]);
      }
      t_inf += seconds_since(t0b);
    }
    // Finished episodes update the shared learning state. Serial: each at once, then its env
    // restarts. Data parallel: every rank's outcomes of this step are applied on every rank in rank
    // order, then the done envs restart from the updated sampler.
    std::vector<EpisodeOutcome> outcomes;
    std::vector<int> done_envs;
    for (int e = 0; e < N; ++e) {
      const auto ue = static_cast<std::size_t>(e);
      if (!storage.dones[off + ue]) continue;
      const auto& ep = episodes[ue];
      if (!res.blew_up[ue]) {
        EpisodeOutcome o;
        o.start = ep.start;
        o.stood = tracker[ue].stood();
        o.kept_up = o.stood && !tracker[ue].fell();
        o.ret = ep.ret;
        o.len = ep.len;
        if (ep.start.kind == StartKind::kStanding) o.upright_s = EpisodeLog::upright_seconds(ep.ho, env->control_dt());
        if (dp)
          outcomes.push_back(o);
        else
          apply_outcome(o, finished, finished_success);
      }
      if (dp)
        done_envs.push_back(e);
      else
        restart(e);
    }
    if (dp) {
      for (const auto& o : merge_outcomes(outcomes)) apply_outcome(o, finished, finished_success);
      for (int e : done_envs) restart(e);
    }
    steps += static_cast<std::int64_t>(N) * ranks;
  }

  // bootstrap values for the last state, GAE, then the two updates side by side
  const auto t_ppo0 = Clock::now();
  observe(false);
  std::vector<float> last_v(static_cast<std::size_t>(N));
  {
    torch::NoGradGuard ng;
    auto v = ac->critic->forward(privileged ? blob(critic_buf.data(), N, critic_dim) : blob(obs_buf.data(), N, obs_dim))
                 .contiguous();
    std::copy(v.data_ptr<float>(), v.data_ptr<float>() + N, last_v.begin());
  }
  storage.compute_returns(last_v, cfg.ppo.gamma, cfg.ppo.lam);
  // The discriminator update (replay → discriminators) and the PPO update (rollout → actor-critic)
  // share no state, so they run concurrently. The discriminator stream is seeded from the runner's
  // generator before PPO draws from it: results do not depend on thread timing.
  const std::uint64_t disc_seed = rng.next();
  DiscStats dstats{};
  double t_disc = 0;
  int disc_skipped = 0;
  std::exception_ptr disc_error;
  auto disc_update = [&] {
    try {
      torch::set_num_threads(std::max(1, cfg.run.threads));  // per-thread setting under OpenMP
      const auto t_disc0 = Clock::now();
      dstats = amp->update(*refs, disc_seed, disc_skipped);
      t_disc = seconds_since(t_disc0);
    } catch (...) {
      disc_error = std::current_exception();
    }
  };
  // Data parallel without MPI_THREAD_MULTIPLE: the two updates' all-reduces must not overlap.
  const bool concurrent = !dp || comm->concurrent_channels();
  std::thread disc_thread;
  if (concurrent) disc_thread = std::thread(disc_update);
  std::vector<double> ppo_stats;
  try {
    ppo_stats = ppo->update(storage, rng);
  } catch (...) {
    if (disc_thread.joinable()) disc_thread.join();
    throw;
  }
  const double t_ppo = seconds_since(t_ppo0);
  if (concurrent)
    disc_thread.join();
  else
    disc_update();
  if (disc_error) std::rethrow_exception(disc_error);
  for (int k = 0; k < disc_skipped; ++k) warn("non-finite discriminator loss: step skipped");

  ++iter;
  const double dt_iter = seconds_since(t_iter);
  wall += dt_iter;
  const double t_sim = sim_seconds - sim_before;
  timing = Timing{t_sim, t_inf - t_sim, t_ppo, t_disc, dt_iter};
  long blow_now = env->total_blowups();
  long nonfinite_now = nonfinite;
  const double samples = static_cast<double>(storage.samples()) * ranks;
  if (dp) {  // job-wide figures: sums over ranks, per-rank means averaged (NaN entries skipped)
    std::vector<double> sums = {reward_sum, alpha_sum, gate_sum[0], gate_sum[1], gate_sum[2],
                                static_cast<double>(blow_now), static_cast<double>(nonfinite)};
    sums.insert(sums.end(), term_sum.begin(), term_sum.end());
    for (std::size_t k = 0; k < 4; ++k) sums.push_back(ppo_stats[k]);
    for (double d : dstats) {
      sums.push_back(std::isfinite(d) ? d : 0.0);
      sums.push_back(std::isfinite(d) ? 1.0 : 0.0);
    }
    merge_row_sums(sums);
    std::size_t at = 0;
    reward_sum = sums[at++];
    alpha_sum = sums[at++];
    for (auto& g : gate_sum) g = sums[at++];
    blow_now = std::lround(sums[at++]);
    nonfinite_now = std::lround(sums[at++]);
    for (auto& t : term_sum) t = sums[at++];
    for (std::size_t k = 0; k < 4; ++k) ppo_stats[k] = sums[at++] / ranks;
    for (auto& d : dstats) {
      const double s = sums[at++], c = sums[at++];
      d = c > 0 ? s / c : std::nan("");
    }
    nonfinite_logged = nonfinite_now;
    blowups_logged = blow_now;
  }
  const double inv = 1.0 / samples;
  std::vector<double> row = {static_cast<double>(iter), static_cast<double>(steps), wall, samples / dt_iter, log.mean_return(), log.mean_length(),
                             reward_sum * inv, alpha_sum * inv, log.mean_upright()};
  for (double s : term_sum) row.push_back(s * inv);
  for (double d : dstats) row.push_back(d);
  for (double g : gate_sum) row.push_back(g * inv);
  for (double v : ppo_stats) row.push_back(v);
  row.push_back(finished > 0 ? finished_success / finished : std::nan(""));
  row.push_back(finished);
  const auto& sm = starts->sampler();
  double pmax = 0, plast = 0;
  for (int j = 0; j < sm.num_templates(); ++j) {
    plast += sm.plasticity(j);
    for (int x = 0; x < sm.num_terrains(); ++x) pmax = std::max(pmax, sm.probability(j, x));
  }
  row.push_back(pmax);
  row.push_back(plast / sm.num_templates());
  row.push_back(static_cast<double>(blow_now));
  row.push_back(static_cast<double>(nonfinite_now));
  row.push_back(timing.sim);
  row.push_back(timing.inference);
  row.push_back(t_ppo);
  row.push_back(t_disc);
  for (const auto& l : starts->labels()) row.push_back(log.success(l));
  row.push_back(starts->phase_min());
  row.push_back(assist.scale());
  blowups_seen = blow_now;
  return row;
}

}  // namespace trainer
