// trainer.cpp — the runner's loop: PPO with a Gaussian MLP policy and three gated least-squares
// AMP discriminators (Sec. III-B, Eq. 1–5), TPP episode starts (Sec. III-D), NaN guards. One
// iteration reads rollout → rewards → update → log; the rooms it calls are rollout_storage, ppo,
// amp, start_policy, assist, episodes (episode bookkeeping and outcomes), sync (data parallel) and
// log_row (the log's columns). trainer_io.cpp writes and reads checkpoints.
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "gait_reference.hpp"
#include "tracking_cost.hpp"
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
  if (!cfg.amp.masked_joints.empty()) amp->mask_features(masked_amp_features(cfg.amp.masked_joints, *env));
  obs_norm = RunningNorm(obs_dim);
  critic_norm = RunningNorm(privileged ? critic_dim : 0);
  starts = std::make_unique<StartPolicy>(cfg, *env);
  assist = AssistSchedule(cfg.assist);
  rng = Rng(cfg.run.seed * unirelo::kSplitMix64Gamma + 17);
  storage = RolloutStorage(steps_per_env, num_envs, obs_dim, privileged ? critic_dim : 0, action_dim);
  if (cfg.ppo.gait_bc > 0) storage.enable_reference();
  if (cfg.ppo.gait_bc > 0 && (cfg.ppo.gait_bc_alpha || cfg.env.walking_starts == "standing")) storage.enable_reference_weight();
  episodes.assign(static_cast<std::size_t>(num_envs), Episode{});
  tracker.clear();
  for (int e = 0; e < num_envs; ++e) tracker.emplace_back(env->control_dt());
  const auto N = static_cast<std::size_t>(num_envs);
  obs_buf.resize(N * obs_dim);
  critic_buf.resize(privileged ? N * critic_dim : 0);
  act_buf.resize(N * action_dim);
  env_act_buf.resize(cfg.env.gait_feedforward > 0 ? N * action_dim : 0);
  if ((cfg.env.gait_feedforward > 0 || cfg.ppo.gait_bc > 0) && action_dim != g1_common::kNumJoints)
    throw std::invalid_argument("env.gait_feedforward / ppo.gait_bc: the swing reference drives the G1's 29 joints, but this env has " +
                                std::to_string(action_dim) + " actions");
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
  // Data parallel: this step's moments wait for the iteration's merge (sync.cpp); the rollout is
  // normalized with the statistics of the iteration's start, the same on every rank.
  // The run's first batch is merged at once (every rank's normalizer is empty at the same step),
  // so no rollout is normalized with empty statistics.
  if (update_norm) (dp ? pending_obs : obs_norm).update(obs_buf.data(), num_envs);
  if (update_norm && privileged) (dp ? pending_critic : critic_norm).update(critic_buf.data(), num_envs);
  if (update_norm && dp && obs_norm.count() == 0) merge_norms();
  obs_norm.normalize(obs_buf.data(), num_envs);
  if (privileged) critic_norm.normalize(critic_buf.data(), num_envs);
}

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
  if (training && !storage.reference.empty()) store_reference(step_index);
  const float* to_env = training && !env_act_buf.empty() ? add_gait_feedforward() : act_buf.data();
  const auto t_step = Clock::now();
  const auto& res = env->step(to_env, assisted ? wrench_buf.data() : nullptr);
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

// env.gait_feedforward: the policy's actions plus the swing reference's leg offsets at each env's
// current phase, in action units (Δq / action_scale). PPO stores and scores act_buf unchanged.
const float* Trainer::Impl::add_gait_feedforward() {
  const SwingReference shape = swing_reference(cfg.reward, cfg.env.gait_feedforward);
  const auto& phase = env->result().gait_phase;
  std::copy(act_buf.begin(), act_buf.end(), env_act_buf.begin());
  for (int e = 0; e < num_envs; ++e) {
    const auto d = leg_offsets(phase.at(static_cast<std::size_t>(e)), shape);
    float* a = env_act_buf.data() + static_cast<std::size_t>(e) * action_dim;
    for (int j = 0; j < kLegJoints; ++j) a[j] += static_cast<float>(d[static_cast<std::size_t>(j)] / cfg.env.action_scale);
  }
  return env_act_buf.data();
}

// ppo.gait_bc: the swing reference's leg targets at the phase each env shows the policy now, in
// action units, into the storage row of this rollout step.
void Trainer::Impl::store_reference(int step_index) {
  const SwingReference shape = swing_reference(cfg.reward, cfg.reward.gait_joint_amp);
  const auto& phase = env->result().gait_phase;
  for (int e = 0; e < num_envs; ++e) {
    const auto d = leg_offsets(phase.at(static_cast<std::size_t>(e)), shape);
    float* r = storage.reference.data() + storage.at(step_index, e) * RolloutStorage::kReferenceDims;
    for (int j = 0; j < kLegJoints; ++j) r[j] = static_cast<float>(d[static_cast<std::size_t>(j)] / cfg.env.action_scale);
    if (!storage.reference_weight.empty())  // ppo.gait_bc_alpha and env.walking_starts
      storage.reference_weight[storage.at(step_index, e)] = static_cast<float>(swing_pull_weight(
          alpha_buf[static_cast<std::size_t>(e)], cfg.ppo.gait_bc_alpha, starts->walks(episodes[static_cast<std::size_t>(e)].start.kind)));
  }
}

void Trainer::Impl::store_step(std::size_t off) {
  std::copy(obs_buf.begin(), obs_buf.end(), storage.actor_obs.begin() + static_cast<std::ptrdiff_t>(off * obs_dim));
  if (privileged)
    std::copy(critic_buf.begin(), critic_buf.end(), storage.critic_obs.begin() + static_cast<std::ptrdiff_t>(off * critic_dim));
  std::copy(act_buf.begin(), act_buf.end(), storage.actions.begin() + static_cast<std::ptrdiff_t>(off * action_dim));
  std::copy(mu_buf.begin(), mu_buf.end(), storage.means.begin() + static_cast<std::ptrdiff_t>(off * action_dim));
  for (int e = 0; e < num_envs; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    storage.log_probs[off + ue] = logp_buf[ue];
    storage.values[off + ue] = val_buf[ue];
    storage.rewards[off + ue] = static_cast<float>(rew_buf[ue] * cfg.ppo.reward_scale);
  }
}

void Trainer::Impl::record_rewards(RolloutSums& sums) {
  const auto& res = env->result();
  for (int e = 0; e < num_envs; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    const double r = rew_buf[ue], alpha = alpha_buf[ue];
    sums.alpha += alpha;
    sums.reward += r;
    const auto g = unirelo::gate_weights(alpha, mode);
    for (int i = 0; i < 3; ++i) sums.gates[static_cast<std::size_t>(i)] += g[i];
    for (std::size_t k = 0; k < terms.size() && !res.blew_up[ue]; ++k) {
      const double v = reward->term(e, static_cast<int>(k));
      if (std::isfinite(v)) sums.terms[k] += v;
    }
    amp->record(e, alpha);
    if (episodes[ue].start.kind == StartKind::kStanding && !res.blew_up[ue]) {
      const WalkProbe p = walk_probe(res.sig(e));
      sums.walk_err += p.err;
      sums.walk_cmd += p.cmd;
      sums.walk_along += p.along;
    }
  }
}

Trainer::Impl::UpdateStats Trainer::Impl::update() {
  // bootstrap values for the last state, GAE, then the two updates side by side
  const auto t_ppo0 = Clock::now();
  const int N = num_envs;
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
  UpdateStats out;
  int disc_skipped = 0;
  std::exception_ptr disc_error;
  auto disc_update = [&] {
    try {
      torch::set_num_threads(std::max(1, cfg.run.threads));  // per-thread setting under OpenMP
      const auto t_disc0 = Clock::now();
      out.disc = amp->update(*refs, disc_seed, disc_skipped);
      out.t_disc = seconds_since(t_disc0);
      ppo->help();  // then this core takes minibatch parts of the PPO update (ppo.minibatch_parts)
    } catch (...) {
      disc_error = std::current_exception();
    }
  };
  // Data parallel without MPI_THREAD_MULTIPLE: the two updates' all-reduces must not overlap.
  const bool concurrent = !dp || comm->concurrent_channels();
  std::thread disc_thread;
  if (concurrent) ppo->open_for_helpers();
  if (concurrent) disc_thread = std::thread(disc_update);
  try {
    out.ppo = ppo->update(storage, rng);
  } catch (...) {
    if (disc_thread.joinable()) disc_thread.join();
    throw;
  }
  out.t_ppo = seconds_since(t_ppo0);
  if (concurrent)
    disc_thread.join();
  else
    disc_update();
  if (disc_error) std::rethrow_exception(disc_error);
  for (int k = 0; k < disc_skipped; ++k) warn("non-finite discriminator loss: step skipped");
  return out;
}

std::vector<double> Trainer::Impl::iterate() {
  const auto t_iter = Clock::now();
  const double sim_before = sim_seconds;
  double t_inf = 0;
  RowFigures f;
  f.sums.terms.assign(terms.size(), 0.0);
  ac->eval();
  // rollout: act, step, rewards, episodes
  for (int t = 0; t < steps_per_env; ++t) {
    const auto t0 = Clock::now();
    act_and_step(true, nullptr, t);
    t_inf += seconds_since(t0);
    if (dp) comm->mark_progress();  // the hang watchdog's evidence (trainer/comm.hpp)
    const std::size_t off = storage.at(t, 0);
    store_step(off);
    record_rewards(f.sums);
    const std::vector<int> timed_out = advance_episodes(off);
    const auto t0b = Clock::now();
    bootstrap_timeouts(timed_out, off);
    if (!timed_out.empty()) t_inf += seconds_since(t0b);
    finish_episodes(off, f.sums);
    steps += static_cast<std::int64_t>(num_envs) * ranks;
  }
  if (dp) sync_rollout(f.sums);  // normalizer moments and episode outcomes, once per iteration
  // update: GAE, then PPO and the discriminators side by side
  const UpdateStats up = update();
  // log
  ++iter;
  f.seconds = seconds_since(t_iter);
  wall += f.seconds;
  const double t_sim = sim_seconds - sim_before;
  timing = Timing{t_sim, t_inf - t_sim, up.t_ppo, up.t_disc, f.seconds};
  f.ppo = up.ppo;
  f.disc = up.disc;
  f.t_ppo = up.t_ppo;
  f.t_disc = up.t_disc;
  f.blowups = env->total_blowups();
  f.nonfinite = nonfinite;
  f.samples = static_cast<double>(storage.samples()) * ranks;
  if (dp) merge_row_figures(f);
  blowups_seen = f.blowups;
  return log_row(f);
}

}  // namespace trainer
