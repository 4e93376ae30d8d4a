// trainer.cpp — PPO with a Gaussian MLP policy, three gated least-squares AMP discriminators with a
// gradient penalty, a replay buffer of policy windows, TPP episode initialization, NaN guards and
// bit-identical checkpoints. The only TU of the learner that includes torch.
#include "trainer/trainer.hpp"

#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "trainer/checkpoint.hpp"
#include "trainer/rl_core.hpp"
#include "unirelo/amp.hpp"
#include "unirelo/gates.hpp"
#include "unirelo/metrics.hpp"
#include "unirelo/sampler.hpp"

namespace trainer {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ---------------------------------------------------------------------------------------------
// Networks
// ---------------------------------------------------------------------------------------------

/// ELU MLP with a linear output layer; layers registered as l0, l1, ... (export reads them by name).
struct MlpImpl : torch::nn::Module {
  MlpImpl(int in, const std::vector<int>& hidden, int out) {
    int prev = in;
    std::vector<int> sizes = hidden;
    sizes.push_back(out);
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      layers.push_back(register_module("l" + std::to_string(i), torch::nn::Linear(prev, sizes[i])));
      prev = sizes[i];
    }
  }
  torch::Tensor forward(torch::Tensor x) {
    for (std::size_t i = 0; i < layers.size(); ++i) {
      x = layers[i]->forward(x);
      if (i + 1 < layers.size()) x = torch::elu(x);
    }
    return x;
  }
  std::vector<torch::nn::Linear> layers;
};
TORCH_MODULE(Mlp);

struct ActorCriticImpl : torch::nn::Module {
  ActorCriticImpl(int obs, int act, const PolicyConfig& p)
      : actor(register_module("actor", Mlp(obs, p.actor_hidden, act))),
        critic(register_module("critic", Mlp(obs, p.critic_hidden, 1))) {
    log_std = register_parameter("log_std", torch::full({act}, std::log(p.init_std)));
    // Small output layer: the untrained mean action is ~0 (the PD default pose) instead of a
    // random obs-dependent offset (the usual PPO detail, e.g. 0.01-gain policy heads).
    torch::NoGradGuard ng;
    auto& head = actor->layers.back();
    head->weight.mul_(0.01);
    head->bias.zero_();
  }
  Mlp actor, critic;
  torch::Tensor log_std;
};
TORCH_MODULE(ActorCritic);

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

torch::Tensor blob(float* p, std::int64_t rows, std::int64_t cols) {
  return torch::from_blob(p, {rows, cols}, torch::kFloat32);
}

bool all_finite(const float* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

unirelo::GateMode gate_mode_of(Variant v) {
  switch (v) {
    case Variant::kHardGated: return unirelo::GateMode::kHard;
    case Variant::kSingleScale: return unirelo::GateMode::kSingle;
    default: return unirelo::GateMode::kContinuous;
  }
}

unirelo::Terrain terrain_of(const std::string& s) {
  if (s == "gravel") return unirelo::Terrain::kGravel;
  if (s == "slope10") return unirelo::Terrain::kSlope10;
  if (s == "slope15") return unirelo::Terrain::kSlope15;
  return unirelo::Terrain::kFlat;
}

/// OpenBLAS (Debian's libtorch BLAS with libopenblas0-pthread) keeps its own thread pool, which
/// torch::set_num_threads does not size. Its idle workers spin and took CPU from the simulator's
/// TBB threads, and two concurrent GEMMs (PPO and discriminator updates run side by side) contended
/// for it: 0.29 s instead of 0.07 s per update. Sized like torch's when the symbol is present; a
/// no-op with the reference BLAS.
void limit_blas_threads(int threads) {
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(std::max(1, threads));
}

constexpr int kMaxHorizon = 10;
/// The fall rule of the library's trial metrics (UprightCondition h_fall / o_fall, the same
/// defaults the TrialTracker and the evaluator use): used by EnvConfig::standing_fall_reset and
/// the seconds-upright measure. NaN counts as a fall, as in TrialTracker.
bool fallen(double h, double o) {
  static const unirelo::UprightCondition<double> kUpright{};
  return !(h >= kUpright.h_fall && o >= kUpright.o_fall);
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// Impl
// -----------------------------------------------------------------------------------------------

struct Trainer::Impl {
  TrainConfig cfg;
  std::unique_ptr<TrainEnv> env;
  std::unique_ptr<ReferenceSource> refs;
  std::unique_ptr<RewardStage> reward;
  int N = 0, O = 0, A = 0, D = 0, T = 0;
  unirelo::GateMode mode = unirelo::GateMode::kContinuous;
  std::array<int, 3> horizon{0, 0, 0};
  std::vector<std::string> terms;
  std::vector<unirelo::Terrain> terrains;
  double gamma = 0.99;
  int max_episode_steps = 500;
  double rho = 1.0, w_gp = 10.0;

  ActorCritic ac{nullptr};
  std::unique_ptr<torch::optim::Adam> opt;
  std::array<Mlp, 3> disc{Mlp(nullptr), Mlp(nullptr), Mlp(nullptr)};
  std::array<std::unique_ptr<torch::optim::Adam>, 3> disc_opt;
  RunningNorm obs_norm, amp_norm;
  ReplayBuffer replay;
  std::unique_ptr<unirelo::TppSampler<double>> sampler;
  Rng rng{1};
  std::unique_ptr<unirelo::AmpHistory<float>> history;
  double lr = 3e-4;

  // per-env episode state
  std::vector<double> ep_return;
  std::vector<int> ep_len;
  std::vector<unirelo::TppCell> ep_cell;
  std::vector<unirelo::TrialTracker<double>> tracker;
  std::vector<std::vector<double>> ep_ho;  // (h, o) per step of the running episode (replayed on resume)

  // bookkeeping
  int iter = 0;
  std::int64_t steps = 0;
  double wall = 0;
  long blowups_seen = 0;
  long nonfinite = 0;
  std::vector<double> recent_returns, recent_lengths;  // completed episodes (last 100)
  std::vector<double> recent_success;
  std::vector<double> recent_upright;  // standing-start episodes (last 100): seconds before the first fall
  Timing timing;
  std::vector<std::string> columns;

  // scratch
  std::vector<float> obs_buf, act_buf, window_buf, phi_buf, frame_buf;

  void warn(const std::string& what) {
    ++nonfinite;
    if (nonfinite <= 20 || nonfinite % 1000 == 0)
      std::fprintf(stderr, "\n[unirelo] warning: %s (non-finite event %ld)\n", what.c_str(), nonfinite);
  }

  void init() {
    N = env->num_envs();
    O = env->obs_dim();
    A = env->action_dim();
    D = env->amp_dim();
    T = cfg.run.steps_per_env;
    UNIRELO_THROW_UNLESS(refs->amp_dim() == D, "reference AMP dim", refs->amp_dim(), "!= env AMP dim", D);
    UNIRELO_THROW_UNLESS(env->num_templates() >= 1, "num_templates =", env->num_templates());
    mode = gate_mode_of(cfg.variant);
    for (int i = 0; i < 3; ++i) horizon[static_cast<std::size_t>(i)] = unirelo::branch_horizon(mode, i);
    terms = reward->term_names();
    for (const auto& t : cfg.env.terrains) terrains.push_back(terrain_of(t));
    gamma = cfg.ppo.gamma;
    max_episode_steps = std::max(1, static_cast<int>(std::lround(cfg.env.episode_seconds / env->control_dt())));
    const unirelo::AmpParams<double> amp_defaults;
    rho = cfg.amp.rho >= 0 ? cfg.amp.rho : amp_defaults.rho;
    w_gp = cfg.amp.gp_weight >= 0 ? cfg.amp.gp_weight : amp_defaults.w_gp;
    lr = cfg.ppo.lr;

    torch::set_num_threads(cfg.run.threads);
    limit_blas_threads(cfg.run.threads);
    torch::manual_seed(cfg.run.seed);
    ac = ActorCritic(O, A, cfg.policy);
    opt = std::make_unique<torch::optim::Adam>(ac->parameters(), torch::optim::AdamOptions(lr));
    for (int i = 0; i < 3; ++i) {
      const int H = horizon[static_cast<std::size_t>(i)];
      if (H == 0) continue;
      disc[static_cast<std::size_t>(i)] = Mlp(H * D, cfg.amp.disc_hidden, 1);
      disc_opt[static_cast<std::size_t>(i)] = std::make_unique<torch::optim::Adam>(
          disc[static_cast<std::size_t>(i)]->parameters(),
          torch::optim::AdamOptions(cfg.amp.disc_lr).weight_decay(cfg.amp.weight_decay));
    }
    obs_norm = RunningNorm(O);
    amp_norm = RunningNorm(D);
    replay = ReplayBuffer(cfg.amp.replay_capacity, kMaxHorizon * D);
    unirelo::TppParams<double> tp;
    if (cfg.tpp.lambda_v >= 0) tp.lambda_v = cfg.tpp.lambda_v;
    if (cfg.tpp.lambda_i >= 0) tp.lambda_i = cfg.tpp.lambda_i;
    if (cfg.tpp.lambda_u >= 0) tp.lambda_u = cfg.tpp.lambda_u;
    tp.mode = cfg.variant == Variant::kNoTpp ? unirelo::SamplerMode::kUniform : unirelo::SamplerMode::kTpp;
    sampler = std::make_unique<unirelo::TppSampler<double>>(env->num_templates(), static_cast<int>(terrains.size()),
                                                            tp, cfg.run.seed ^ 0x7470707370ull);
    rng = Rng(cfg.run.seed * 0x9E3779B97F4A7C15ull + 17);
    history = std::make_unique<unirelo::AmpHistory<float>>(N, D, kMaxHorizon);
    ep_return.assign(static_cast<std::size_t>(N), 0.0);
    ep_len.assign(static_cast<std::size_t>(N), 0);
    ep_cell.assign(static_cast<std::size_t>(N), unirelo::TppCell{});
    tracker.clear();
    for (int e = 0; e < N; ++e) tracker.emplace_back(env->control_dt());
    ep_ho.assign(static_cast<std::size_t>(N), {});
    obs_buf.resize(static_cast<std::size_t>(N) * O);
    act_buf.resize(static_cast<std::size_t>(N) * A);
    frame_buf.resize(static_cast<std::size_t>(D));
    phi_buf.resize(static_cast<std::size_t>(N) * 3);

    // AMP normalizer: fitted on reference frames once (fixed afterwards, so Φ sees a stable input map).
    std::vector<float> frames(static_cast<std::size_t>(4096) * D);
    refs->sample_frames(4096, rng.next(), frames.data());
    amp_norm.update(frames.data(), 4096);

    build_columns();
    reset_all_envs(false);
  }

  void build_columns() {
    columns = {"iteration", "env_steps", "wall_s", "steps_per_s", "mean_return", "mean_episode_length",
               "mean_step_reward", "mean_alpha", "standing_upright_s"};
    for (const auto& t : terms) columns.push_back("r_" + t);
    for (const char* b : {"frame", "seq", "gait"}) {
      columns.push_back(std::string("d_") + b + "_ref");
      columns.push_back(std::string("d_") + b + "_pol");
      columns.push_back(std::string("d_") + b + "_loss");
      columns.push_back(std::string("d_") + b + "_gp");
    }
    for (const char* b : {"frame", "seq", "gait"}) columns.push_back(std::string("gate_") + b);
    for (const char* c : {"loss_policy", "loss_value", "entropy", "kl", "lr", "action_std", "tpp_success_rate",
                          "tpp_episodes", "tpp_max_prob", "tpp_mean_plasticity", "blowups", "nonfinite",
                          "t_sim", "t_inference", "t_ppo", "t_disc"})
      columns.push_back(c);
  }

  ResetRequest draw_reset(int e, std::uint64_t seed_word) {
    const unirelo::TppCell cell = sampler->sample_at(rng.uniform01<double>());
    ep_cell[static_cast<std::size_t>(e)] = cell;
    ResetRequest r;
    r.template_index = cell.template_index;
    r.terrain = terrains[static_cast<std::size_t>(cell.terrain_index)];
    // Curriculum aid: a standing start (template -1) is marked in ep_cell so TPP never sees it.
    // The extra draw happens only when the option is on, so default runs are unchanged.
    if (cfg.env.standing_fraction > 0 && rng.uniform01<double>() < cfg.env.standing_fraction) {
      r.template_index = -1;
      ep_cell[static_cast<std::size_t>(e)].template_index = -1;
    }
    if (rng.uniform01<double>() >= cfg.command.zero_fraction) {
      r.command = {rng_uniform(rng, cfg.command.vx[0], cfg.command.vx[1]),
                   rng_uniform(rng, cfg.command.vy[0], cfg.command.vy[1]),
                   rng_uniform(rng, cfg.command.wz[0], cfg.command.wz[1])};
    }
    r.seed = seed_word;
    return r;
  }

  void start_episode(int e, const ResetRequest& r) {
    env->reset(e, r);
    reward->reset_env(e, *env);
    env->amp_frame(e, frame_buf.data());
    if (!all_finite(frame_buf.data(), frame_buf.size())) std::fill(frame_buf.begin(), frame_buf.end(), 0.f);
    history->reset(e, frame_buf.data());
    ep_return[static_cast<std::size_t>(e)] = 0;
    ep_len[static_cast<std::size_t>(e)] = 0;
    tracker[static_cast<std::size_t>(e)].reset();
    ep_ho[static_cast<std::size_t>(e)].clear();
  }

  void reset_all_envs(bool /*eval*/) {
    for (int e = 0; e < N; ++e) start_episode(e, draw_reset(e, rng.next()));
  }

  /// Reads observations, replaces non-finite envs (reset), returns normalized copy in obs_buf.
  void read_observations(bool update_norm) {
    const float* raw = env->observations();
    for (int e = 0; e < N; ++e) {
      const float* col = raw + static_cast<std::size_t>(e) * O;
      if (!all_finite(col, static_cast<std::size_t>(O))) {
        warn("non-finite observation in env " + std::to_string(e) + ": env reset");
        start_episode(e, draw_reset(e, rng.next()));
        raw = env->observations();
        col = raw + static_cast<std::size_t>(e) * O;
      }
      float* dst = obs_buf.data() + static_cast<std::size_t>(e) * O;
      if (all_finite(col, static_cast<std::size_t>(O)))
        std::copy(col, col + O, dst);
      else
        std::fill(dst, dst + O, 0.f);
    }
    if (update_norm) obs_norm.update(obs_buf.data(), N);
    obs_norm.normalize(obs_buf.data(), N);
  }

  /// Φ_i on every env's current window (no grad); writes phi_buf (env-major, 3 per env).
  void discriminate_current() {
    std::fill(phi_buf.begin(), phi_buf.end(), 0.f);
    torch::NoGradGuard ng;
    for (int i = 0; i < 3; ++i) {
      const int H = horizon[static_cast<std::size_t>(i)];
      if (H == 0) continue;
      window_buf.resize(static_cast<std::size_t>(N) * H * D);
      history->gather(H, window_buf.data(), H * D, N);
      amp_norm.normalize(window_buf.data(), N * H);
      const auto phi = disc[static_cast<std::size_t>(i)]->forward(blob(window_buf.data(), N, H * D)).contiguous();
      const float* p = phi.data_ptr<float>();
      for (int e = 0; e < N; ++e) phi_buf[static_cast<std::size_t>(3 * e + i)] = p[e];
    }
  }

  std::vector<double> iterate() {
    const auto t_iter = Clock::now();
    double t_sim = 0, t_inf = 0;
    const std::size_t TN = static_cast<std::size_t>(T) * N;
    std::vector<float> b_obs(TN * O), b_act(TN * A), b_logp(TN), b_val(TN), b_rew(TN), b_mu(TN * A);
    std::vector<std::uint8_t> b_done(TN);
    std::vector<double> term_sum(terms.size(), 0.0);
    double alpha_sum = 0, reward_sum = 0;
    std::array<double, 3> gate_sum{0, 0, 0};
    int finished = 0;
    double finished_success = 0;
    std::vector<float> noise(static_cast<std::size_t>(N) * A);

    ac->eval();
    for (int t = 0; t < T; ++t) {
      auto t0 = Clock::now();
      read_observations(true);
      const std::size_t off = static_cast<std::size_t>(t) * N;
      std::copy(obs_buf.begin(), obs_buf.end(), b_obs.begin() + static_cast<std::ptrdiff_t>(off * O));
      {
        torch::NoGradGuard ng;
        auto obs_t = blob(obs_buf.data(), N, O);
        auto mu = ac->actor->forward(obs_t).contiguous();
        auto v = ac->critic->forward(obs_t).contiguous();
        auto log_std = ac->log_std.contiguous();
        const float* pm = mu.data_ptr<float>();
        const float* pv = v.data_ptr<float>();
        const float* ls = log_std.data_ptr<float>();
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
          b_logp[off + e] = static_cast<float>(c - 0.5 * sq);
          b_val[off + e] = pv[e];
        }
        std::copy(pm, pm + static_cast<std::ptrdiff_t>(N) * A, b_mu.begin() + static_cast<std::ptrdiff_t>(off * A));
        std::copy(act_buf.begin(), act_buf.end(), b_act.begin() + static_cast<std::ptrdiff_t>(off * A));
      }
      t_inf += seconds_since(t0);

      t0 = Clock::now();
      env->step(act_buf.data());
      t_sim += seconds_since(t0);

      t0 = Clock::now();
      reward->evaluate(*env);
      for (int e = 0; e < N; ++e) {
        env->amp_frame(e, frame_buf.data());
        if (!all_finite(frame_buf.data(), frame_buf.size())) std::fill(frame_buf.begin(), frame_buf.end(), 0.f);
        history->push(e, frame_buf.data());
      }
      discriminate_current();
      reward->apply_style(phi_buf.data());

      std::vector<int> timed_out;
      for (int e = 0; e < N; ++e) {
        const auto ue = static_cast<std::size_t>(e);
        double r = reward->total(e);
        double alpha = reward->alpha(e);
        bool bad = false;
        if (!std::isfinite(r) || !std::isfinite(alpha)) {
          warn("non-finite reward/alpha in env " + std::to_string(e) + ": zeroed, env reset");
          r = 0;
          alpha = 0;
          bad = true;
        }
        alpha_sum += alpha;
        reward_sum += r;
        const auto g = unirelo::gate_weights(alpha, mode);
        for (int i = 0; i < 3; ++i) gate_sum[static_cast<std::size_t>(i)] += g[i];
        for (std::size_t k = 0; k < terms.size(); ++k) {
          const double v = reward->term(e, static_cast<int>(k));
          if (std::isfinite(v)) term_sum[k] += v;
        }
        // policy window (10 frames) into the replay buffer with its α
        replay.push(history->window(e, kMaxHorizon).data(), static_cast<float>(alpha));
        b_rew[off + ue] = static_cast<float>(r * cfg.ppo.reward_scale);
        ep_return[ue] += r;
        ep_len[ue] += 1;
        const auto& s = env->signals(e);
        unirelo::TrialSample<double> ts;
        ts.h = s.h;
        ts.o = s.o;
        tracker[ue].step(ts);
        ep_ho[ue].push_back(s.h);
        ep_ho[ue].push_back(s.o);
        const bool blew = env->blew_up(e);
        // A fallen standing start ends as a truncation (see EnvConfig::standing_fall_reset).
        const bool fell = cfg.env.standing_fall_reset && ep_cell[ue].template_index < 0 &&
                          fallen(s.h, s.o);
        const bool timeout = ep_len[ue] >= max_episode_steps || fell;
        b_done[off + ue] = (blew || bad || timeout) ? 1 : 0;
        if (timeout && !blew && !bad) timed_out.push_back(e);
      }
      t_inf += seconds_since(t0);

      // time-out bootstrap: r += γ V(s_T) on the post-step observation (before the reset)
      if (!timed_out.empty()) {
        t0 = Clock::now();
        const float* raw = env->observations();
        std::vector<float> tob(timed_out.size() * static_cast<std::size_t>(O));
        for (std::size_t k = 0; k < timed_out.size(); ++k)
          std::copy(raw + static_cast<std::size_t>(timed_out[k]) * O, raw + static_cast<std::size_t>(timed_out[k] + 1) * O,
                    tob.begin() + static_cast<std::ptrdiff_t>(k * O));
        if (all_finite(tob.data(), tob.size())) {
          obs_norm.normalize(tob.data(), static_cast<int>(timed_out.size()));
          torch::NoGradGuard ng;
          auto v = ac->critic->forward(blob(tob.data(), static_cast<std::int64_t>(timed_out.size()), O)).contiguous();
          for (std::size_t k = 0; k < timed_out.size(); ++k)
            b_rew[off + static_cast<std::size_t>(timed_out[k])] += static_cast<float>(gamma * v.data_ptr<float>()[k]);
        }
        t_inf += seconds_since(t0);
      }

      for (int e = 0; e < N; ++e) {
        const auto ue = static_cast<std::size_t>(e);
        if (!b_done[off + ue]) continue;
        if (!env->blew_up(e)) {
          const bool success = tracker[ue].stood();
          if (ep_cell[ue].template_index >= 0) sampler->update(ep_cell[ue], success, ep_return[ue]);
          push_recent(ep_return[ue], ep_len[ue], success);
          if (ep_cell[ue].template_index < 0) push_upright(ep_ho[ue]);
          ++finished;
          finished_success += success ? 1 : 0;
        }
        start_episode(e, draw_reset(e, rng.next()));
      }
      steps += N;
    }

    // bootstrap values for the last state
    const auto t_ppo0 = Clock::now();
    read_observations(false);
    std::vector<float> last_v(static_cast<std::size_t>(N));
    {
      torch::NoGradGuard ng;
      auto v = ac->critic->forward(blob(obs_buf.data(), N, O)).contiguous();
      std::copy(v.data_ptr<float>(), v.data_ptr<float>() + N, last_v.begin());
    }
    std::vector<float> adv, ret;
    compute_gae(b_rew, b_val, b_done, last_v, T, N, cfg.ppo.gamma, cfg.ppo.lam, adv, ret);
    // The discriminator update (replay buffer → discriminators) and the PPO update (rollout →
    // actor-critic) share no state, so they run concurrently on the two cores. The discriminator
    // stream is seeded from the trainer's generator before PPO draws from it: results do not depend
    // on thread timing.
    const std::uint64_t disc_seed = rng.next();
    std::array<double, 12> dstats{};
    double t_disc = 0;
    int disc_skipped = 0;
    std::exception_ptr disc_error;
    std::thread disc_thread([&] {
      try {
        torch::set_num_threads(std::max(1, cfg.run.threads));  // per-thread setting under OpenMP
        const auto t_disc0 = Clock::now();
        dstats = disc_update(disc_seed, disc_skipped);
        t_disc = seconds_since(t_disc0);
      } catch (...) {
        disc_error = std::current_exception();
      }
    });
    std::vector<double> ppo_stats;
    try {
      ppo_stats = ppo_update(b_obs, b_act, b_logp, b_val, b_mu, adv, ret);
    } catch (...) {
      disc_thread.join();
      throw;
    }
    const double t_ppo = seconds_since(t_ppo0);
    disc_thread.join();
    if (disc_error) std::rethrow_exception(disc_error);
    for (int k = 0; k < disc_skipped; ++k) warn("non-finite discriminator loss: step skipped");

    ++iter;
    const double dt_iter = seconds_since(t_iter);
    wall += dt_iter;
    timing = Timing{t_sim, t_inf, t_ppo, t_disc, dt_iter};
    const long blow_now = env->total_blowups();

    std::vector<double> row;
    const double inv = 1.0 / static_cast<double>(TN);
    row.push_back(iter);
    row.push_back(static_cast<double>(steps));
    row.push_back(wall);
    row.push_back(static_cast<double>(TN) / dt_iter);
    row.push_back(mean_of(recent_returns));
    row.push_back(mean_of(recent_lengths));
    row.push_back(reward_sum * inv);
    row.push_back(alpha_sum * inv);
    row.push_back(mean_of(recent_upright));
    for (double s : term_sum) row.push_back(s * inv);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) row.push_back(dstats[static_cast<std::size_t>(4 * i + k)]);
    for (double g : gate_sum) row.push_back(g * inv);
    for (double v : ppo_stats) row.push_back(v);
    row.push_back(finished > 0 ? finished_success / finished : std::nan(""));
    row.push_back(finished);
    double pmax = 0, plast = 0;
    for (int j = 0; j < sampler->num_templates(); ++j) {
      plast += sampler->plasticity(j);
      for (int x = 0; x < sampler->num_terrains(); ++x) pmax = std::max(pmax, sampler->probability(j, x));
    }
    row.push_back(pmax);
    row.push_back(plast / sampler->num_templates());
    row.push_back(static_cast<double>(blow_now));
    row.push_back(static_cast<double>(nonfinite));
    row.push_back(t_sim);
    row.push_back(t_inf);
    row.push_back(t_ppo);
    row.push_back(t_disc);
    blowups_seen = blow_now;
    return row;
  }

  static double mean_of(const std::vector<double>& v) {
    if (v.empty()) return std::nan("");
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  }
  /// The recent_* histories keep the last 100 completed episodes.
  static void push_capped(std::vector<double>& v, double x) {
    v.push_back(x);
    if (v.size() > 100) v.erase(v.begin());
  }
  void push_recent(double ret, int len, bool success) {
    push_capped(recent_returns, ret);
    push_capped(recent_lengths, len);
    push_capped(recent_success, success ? 1 : 0);
  }

  /// Seconds a standing start stayed up: steps before the first fallen(h, o) (the fall rule of
  /// EnvConfig::standing_fall_reset), from the episode's (h, o) trace.
  void push_upright(const std::vector<double>& ho) {
    std::size_t k = 0;
    while (k + 1 < ho.size() && !fallen(ho[k], ho[k + 1])) k += 2;
    push_capped(recent_upright, static_cast<double>(k / 2) * env->control_dt());
  }

  // ---------------------------------------------------------------------------------------------
  // Checkpoints
  // ---------------------------------------------------------------------------------------------

  std::string dims_bytes() const {
    ByteWriter w;
    for (int v : {N, O, A, D, T, static_cast<int>(cfg.variant), horizon[0], horizon[1], horizon[2],
                  sampler->num_templates(), sampler->num_terrains()})
      w.pod(v);
    return w.take();
  }

  std::string policy_bytes() const {
    ByteWriter w;
    w.pod(O);
    w.pod(A);
    const auto& layers = ac->actor->layers;
    w.pod(static_cast<int>(layers.size()));
    for (const auto& l : layers) {
      auto W = l->weight.detach().contiguous();
      auto b = l->bias.detach().contiguous();
      w.pod(static_cast<int>(W.size(0)));
      w.pod(static_cast<int>(W.size(1)));
      w.vec(std::vector<float>(W.data_ptr<float>(), W.data_ptr<float>() + W.numel()));
      w.vec(std::vector<float>(b.data_ptr<float>(), b.data_ptr<float>() + b.numel()));
    }
    std::vector<float> mean(static_cast<std::size_t>(O)), denom(static_cast<std::size_t>(O));
    for (int i = 0; i < O; ++i) {
      mean[static_cast<std::size_t>(i)] = static_cast<float>(obs_norm.mean(i));
      denom[static_cast<std::size_t>(i)] = static_cast<float>(obs_norm.stddev(i) + RunningNorm::kEps);
    }
    w.vec(mean);
    w.vec(denom);
    w.pod(RunningNorm::kClip);
    return w.take();
  }

  std::string state_bytes() const {
    ByteWriter w;
    w.pod(iter);
    w.pod(steps);
    w.pod(wall);
    w.pod(nonfinite);
    w.pod(blowups_seen);
    w.pod(lr);
    w.vec(recent_returns);
    w.vec(recent_lengths);
    w.vec(recent_success);
    w.vec(ep_return);
    w.vec(ep_len);
    std::vector<int> cells;
    for (const auto& c : ep_cell) {
      cells.push_back(c.template_index);
      cells.push_back(c.terrain_index);
    }
    w.vec(cells);
    for (int e = 0; e < N; ++e) w.vec(ep_ho[static_cast<std::size_t>(e)]);
    std::vector<float> hist(static_cast<std::size_t>(N) * kMaxHorizon * D);
    history->gather(kMaxHorizon, hist.data(), kMaxHorizon * D, N);
    w.vec(hist);
    const auto st = rng.state();
    for (auto x : st) w.pod(x);
    w.vec(recent_upright);
    return w.take();
  }

  void load_state_bytes(const std::string& bytes, const std::string& path, bool restore_episodes) {
    ByteReader r(bytes, "checkpoint " + path + " section 'state'");
    iter = r.pod<int>();
    steps = r.pod<std::int64_t>();
    wall = r.pod<double>();
    nonfinite = r.pod<long>();
    blowups_seen = r.pod<long>();
    lr = r.pod<double>();
    recent_returns = r.vec<double>();
    recent_lengths = r.vec<double>();
    recent_success = r.vec<double>();
    auto er = r.vec<double>();
    auto el = r.vec<int>();
    auto cells = r.vec<int>();
    std::vector<std::vector<double>> ho(static_cast<std::size_t>(N));
    for (int e = 0; e < N; ++e) ho[static_cast<std::size_t>(e)] = r.vec<double>();
    auto hist = r.vec<float>();
    Rng::State st;
    for (auto& x : st) x = r.pod<std::uint64_t>();
    recent_upright = r.vec<double>();
    if (!r.done()) r.fail("trailing bytes");
    if (er.size() != static_cast<std::size_t>(N) || el.size() != er.size() || cells.size() != 2 * er.size() ||
        hist.size() != static_cast<std::size_t>(N) * kMaxHorizon * D)
      r.fail("per-env arrays do not match num_envs " + std::to_string(N));
    rng.set_state(st);
    for (auto& g : opt->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    if (!restore_episodes) {
      reset_all_envs(false);
      return;
    }
    ep_return = er;
    ep_len = el;
    ep_ho = ho;
    for (int e = 0; e < N; ++e) {
      const auto ue = static_cast<std::size_t>(e);
      ep_cell[ue] = unirelo::TppCell{cells[2 * ue], cells[2 * ue + 1]};
      tracker[ue].reset();
      for (std::size_t k = 0; k + 1 < ep_ho[ue].size(); k += 2) {
        unirelo::TrialSample<double> ts;
        ts.h = ep_ho[ue][k];
        ts.o = ep_ho[ue][k + 1];
        tracker[ue].step(ts);
      }
      const float* w0 = hist.data() + ue * kMaxHorizon * D;
      history->reset(e, w0);
      for (int h = 1; h < kMaxHorizon; ++h) history->push(e, w0 + static_cast<std::size_t>(h) * D);
    }
  }

  Sections make_sections() const {
    Sections s;
    s["config"] = to_yaml(cfg);
    s["dims"] = dims_bytes();
    s["actor_critic"] = module_bytes(*ac);
    s["optimizer"] = optim_bytes(*opt);
    for (int i = 0; i < 3; ++i) {
      if (horizon[static_cast<std::size_t>(i)] == 0) continue;
      s["disc" + std::to_string(i)] = module_bytes(*disc[static_cast<std::size_t>(i)]);
      s["disc_optimizer" + std::to_string(i)] = optim_bytes(*disc_opt[static_cast<std::size_t>(i)]);
    }
    ByteWriter n1, n2, rp;
    obs_norm.save(n1);
    amp_norm.save(n2);
    replay.save(rp);
    s["obs_norm"] = n1.take();
    s["amp_norm"] = n2.take();
    s["replay"] = rp.take();
    std::ostringstream os;
    sampler->save(os);
    s["sampler"] = os.str();
    s["state"] = state_bytes();
    s["reward_state"] = reward->save_state();
    std::string env_state;
    s["env_state_valid"] = env->save_state(&env_state) ? "1" : "0";
    s["env_state"] = env_state;
    s["policy"] = policy_bytes();
    s["metadata"] = env->policy_metadata_json();
    return s;
  }

  void load_sections(const Sections& s, const std::string& path) {
    // dimensions first: a mismatch is reported by name
    {
      ByteReader r(section(s, "dims", path), "checkpoint " + path + " section 'dims'");
      const char* names[] = {"num_envs", "obs_dim", "action_dim", "amp_dim", "steps_per_env", "variant",
                             "horizon_frame", "horizon_seq", "horizon_gait", "num_templates", "num_terrains"};
      const int mine[] = {N, O, A, D, T, static_cast<int>(cfg.variant), horizon[0], horizon[1], horizon[2],
                          sampler->num_templates(), sampler->num_terrains()};
      for (int k = 0; k < 11; ++k) {
        const int v = r.pod<int>();
        if (v != mine[k])
          throw std::runtime_error("checkpoint " + path + ": " + names[k] + " is " + std::to_string(v) +
                                   " in the checkpoint but " + std::to_string(mine[k]) + " in this run");
      }
    }
    {
      // network shapes: compare the structural config keys
      const TrainConfig stored = parse_config(section(s, "config", path), "checkpoint " + path + " config");
      auto list = [](const std::vector<int>& v) {
        std::string t;
        for (int x : v) t += std::to_string(x) + " ";
        return t;
      };
      const std::pair<const char*, std::pair<std::string, std::string>> checks[] = {
          {"policy.actor_hidden", {list(stored.policy.actor_hidden), list(cfg.policy.actor_hidden)}},
          {"policy.critic_hidden", {list(stored.policy.critic_hidden), list(cfg.policy.critic_hidden)}},
          {"amp.disc_hidden", {list(stored.amp.disc_hidden), list(cfg.amp.disc_hidden)}},
          {"amp.replay_capacity",
           {std::to_string(stored.amp.replay_capacity), std::to_string(cfg.amp.replay_capacity)}}};
      for (const auto& [key, vals] : checks)
        if (vals.first != vals.second)
          throw std::runtime_error("checkpoint " + path + ": " + key + " is [" + vals.first +
                                   "] in the checkpoint but [" + vals.second + "] in this run");
    }
    try {
      module_load(*ac, section(s, "actor_critic", path));
      optim_load(*opt, section(s, "optimizer", path));
      for (int i = 0; i < 3; ++i) {
        if (horizon[static_cast<std::size_t>(i)] == 0) continue;
        module_load(*disc[static_cast<std::size_t>(i)], section(s, "disc" + std::to_string(i), path));
        optim_load(*disc_opt[static_cast<std::size_t>(i)], section(s, "disc_optimizer" + std::to_string(i), path));
      }
    } catch (const c10::Error& e) {
      throw std::runtime_error("checkpoint " + path + ": network/optimizer state does not load: " + e.what_without_backtrace());
    }
    {
      ByteReader r1(section(s, "obs_norm", path), "checkpoint " + path + " section 'obs_norm'");
      obs_norm.load(r1, O);
      ByteReader r2(section(s, "amp_norm", path), "checkpoint " + path + " section 'amp_norm'");
      amp_norm.load(r2, D);
      ByteReader r3(section(s, "replay", path), "checkpoint " + path + " section 'replay'");
      replay.load(r3);
    }
    {
      std::istringstream is(section(s, "sampler", path));
      try {
        auto loaded = unirelo::TppSampler<double>::load(is);
        if (loaded.num_templates() != sampler->num_templates() || loaded.num_terrains() != sampler->num_terrains())
          throw std::runtime_error("sampler shape mismatch");
        *sampler = std::move(loaded);
      } catch (const std::exception& e) {
        throw std::runtime_error("checkpoint " + path + ": sampler: " + e.what());
      }
    }
    reward->load_state(section(s, "reward_state", path));
    bool env_ok = false;
    if (section(s, "env_state_valid", path) == "1") env_ok = env->load_state(section(s, "env_state", path));
    if (!env_ok)
      std::fprintf(stderr, "[unirelo] note: this environment cannot restore its physics state; every env starts a "
                           "new episode on resume (learning state is restored exactly)\n");
    load_state_bytes(section(s, "state", path), path, env_ok);
  }

  EvalSummary evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic) {
    EvalSummary out;
    Rng erng(seed);
    Rng nrng(seed ^ 0x6E6F697365ull);  // action noise (stochastic mode), independent of the resets
    double ret_sum = 0, step_sum = 0, alpha_sum = 0, success = 0, style_sum = 0, upright_sum = 0;
    int style_index = -1;
    for (std::size_t k = 0; k < terms.size(); ++k)
      if (terms[k] == "style") style_index = static_cast<int>(k);
    std::int64_t nsteps = 0;
    ac->eval();
    std::vector<int> fall_step(static_cast<std::size_t>(N)), standing(static_cast<std::size_t>(N));
    for (int round = 0; round < episodes_per_env; ++round) {
      for (int e = 0; e < N; ++e) {
        ResetRequest r;
        r.template_index = static_cast<int>(rng_below(erng, static_cast<std::uint64_t>(env->num_templates())));
        r.terrain = terrains[rng_below(erng, terrains.size())];
        if (cfg.env.standing_fraction > 0 && erng.uniform01<double>() < cfg.env.standing_fraction)
          r.template_index = -1;  // same start distribution as training
        if (erng.uniform01<double>() >= cfg.command.zero_fraction)
          r.command = {rng_uniform(erng, cfg.command.vx[0], cfg.command.vx[1]),
                       rng_uniform(erng, cfg.command.vy[0], cfg.command.vy[1]),
                       rng_uniform(erng, cfg.command.wz[0], cfg.command.wz[1])};
        r.seed = erng.next();
        start_episode(e, r);
        standing[static_cast<std::size_t>(e)] = r.template_index < 0 ? 1 : 0;
        fall_step[static_cast<std::size_t>(e)] = -1;
      }
      std::vector<double> ret(static_cast<std::size_t>(N), 0.0);
      for (int t = 0; t < max_episode_steps; ++t) {
        read_observations(false);
        {
          torch::NoGradGuard ng;
          auto mu = ac->actor->forward(blob(obs_buf.data(), N, O)).contiguous();
          std::copy(mu.data_ptr<float>(), mu.data_ptr<float>() + static_cast<std::ptrdiff_t>(N) * A, act_buf.begin());
          if (stochastic) {
            auto ls = ac->log_std.contiguous();
            for (int e = 0; e < N; ++e)
              for (int a = 0; a < A; ++a)
                act_buf[static_cast<std::size_t>(e) * A + a] +=
                    static_cast<float>(std::exp(static_cast<double>(ls.data_ptr<float>()[a])) * rng_normal(nrng));
          }
        }
        env->step(act_buf.data());
        reward->evaluate(*env);
        for (int e = 0; e < N; ++e) {
          env->amp_frame(e, frame_buf.data());
          if (!all_finite(frame_buf.data(), frame_buf.size())) std::fill(frame_buf.begin(), frame_buf.end(), 0.f);
          history->push(e, frame_buf.data());
        }
        discriminate_current();
        reward->apply_style(phi_buf.data());
        for (int e = 0; e < N; ++e) {
          const auto ue = static_cast<std::size_t>(e);
          double r = reward->total(e), a = reward->alpha(e);
          if (!std::isfinite(r)) r = 0;
          if (!std::isfinite(a)) a = 0;
          ret[ue] += r;
          step_sum += r;
          if (style_index >= 0) {
            const double st = reward->term(e, style_index);
            if (std::isfinite(st)) style_sum += rho * st;
          }
          alpha_sum += a;
          ++nsteps;
          unirelo::TrialSample<double> ts;
          ts.h = env->signals(e).h;
          ts.o = env->signals(e).o;
          tracker[ue].step(ts);
          if (fall_step[ue] < 0 && fallen(ts.h, ts.o)) fall_step[ue] = t;
        }
      }
      for (int e = 0; e < N; ++e) {
        ret_sum += ret[static_cast<std::size_t>(e)];
        success += tracker[static_cast<std::size_t>(e)].stood() ? 1 : 0;
        ++out.episodes;
        if (standing[static_cast<std::size_t>(e)]) {
          const int f = fall_step[static_cast<std::size_t>(e)];
          upright_sum += (f < 0 ? max_episode_steps : f) * env->control_dt();
          ++out.standing_episodes;
        }
      }
    }
    if (out.episodes > 0) {
      out.mean_return = ret_sum / out.episodes;
      out.mean_return_without_style = (ret_sum - style_sum) / out.episodes;
      out.success_rate = success / out.episodes;
    }
    out.standing_upright_s = out.standing_episodes > 0 ? upright_sum / out.standing_episodes : std::nan("");
    if (nsteps > 0) {
      out.mean_step_reward = step_sum / static_cast<double>(nsteps);
      out.mean_alpha = alpha_sum / static_cast<double>(nsteps);
    }
    reset_all_envs(false);
    return out;
  }

  /// PPO: clipped surrogate, clipped value loss, entropy bonus, global grad-norm clip, optional
  /// KL-adaptive learning rate. Returns {policy loss, value loss, entropy, kl, lr, action std}.
  std::vector<double> ppo_update(const std::vector<float>& obs, const std::vector<float>& act,
                                 const std::vector<float>& logp_old, const std::vector<float>& val_old,
                                 const std::vector<float>& mu_old, const std::vector<float>& adv,
                                 const std::vector<float>& ret) {
    ac->train();
    const std::int64_t S = static_cast<std::int64_t>(T) * N;
    auto t_obs = torch::from_blob(const_cast<float*>(obs.data()), {S, O}, torch::kFloat32);
    auto t_act = torch::from_blob(const_cast<float*>(act.data()), {S, A}, torch::kFloat32);
    auto t_logp = torch::from_blob(const_cast<float*>(logp_old.data()), {S}, torch::kFloat32);
    auto t_val = torch::from_blob(const_cast<float*>(val_old.data()), {S}, torch::kFloat32);
    auto t_mu = torch::from_blob(const_cast<float*>(mu_old.data()), {S, A}, torch::kFloat32);
    auto t_adv = torch::from_blob(const_cast<float*>(adv.data()), {S}, torch::kFloat32);
    auto t_ret = torch::from_blob(const_cast<float*>(ret.data()), {S}, torch::kFloat32);
    torch::Tensor old_std;
    {
      torch::NoGradGuard ng;
      old_std = ac->log_std.exp().clone();
    }
    const int M = cfg.ppo.minibatches;
    const std::int64_t mb = S / M;
    double sp = 0, sv = 0, se = 0, sk = 0;
    int count = 0;
    std::vector<std::int64_t> perm(static_cast<std::size_t>(S));
    for (int ep = 0; ep < cfg.ppo.epochs; ++ep) {
      for (std::int64_t i = 0; i < S; ++i) perm[static_cast<std::size_t>(i)] = i;
      for (std::int64_t i = S - 1; i > 0; --i)
        std::swap(perm[static_cast<std::size_t>(i)],
                  perm[static_cast<std::size_t>(rng_below(rng, static_cast<std::uint64_t>(i + 1)))]);
      auto t_perm = torch::from_blob(perm.data(), {S}, torch::kInt64);
      for (int m = 0; m < M; ++m) {
        auto idx = t_perm.slice(0, m * mb, (m + 1) * mb);
        auto o = t_obs.index_select(0, idx);
        auto a = t_act.index_select(0, idx);
        auto lp_old = t_logp.index_select(0, idx);
        auto v_old = t_val.index_select(0, idx);
        auto r = t_ret.index_select(0, idx);
        auto ad = t_adv.index_select(0, idx);
        ad = (ad - ad.mean()) / (ad.std() + 1e-8);
        auto mu = ac->actor->forward(o);
        auto log_std = ac->log_std;
        auto std_ = log_std.exp();
        auto lp = (-0.5 * ((a - mu) / std_).pow(2) - log_std - 0.5 * std::log(2.0 * M_PI)).sum(1);
        auto ratio = (lp - lp_old).exp();
        auto surr = -torch::min(ratio * ad, ratio.clamp(1.0 - cfg.ppo.clip, 1.0 + cfg.ppo.clip) * ad).mean();
        auto v = ac->critic->forward(o).squeeze(1);
        auto v_clip = v_old + (v - v_old).clamp(-cfg.ppo.clip, cfg.ppo.clip);
        auto vloss = torch::max((v - r).pow(2), (v_clip - r).pow(2)).mean();
        auto entropy = (log_std + 0.5 * std::log(2.0 * M_PI * M_E)).sum();
        auto loss = surr + cfg.ppo.value_coef * vloss - cfg.ppo.entropy_coef * entropy;
        double kl_v = 0;
        {
          torch::NoGradGuard ng;
          auto mo = t_mu.index_select(0, idx);
          auto kl = (torch::log(std_ / old_std) + (old_std.pow(2) + (mo - mu).pow(2)) / (2.0 * std_.pow(2)) - 0.5)
                        .sum(1)
                        .mean();
          kl_v = kl.item<double>();
        }
        const double lv = loss.item<double>();
        if (!std::isfinite(lv)) {
          warn("non-finite PPO loss: minibatch skipped");
          continue;
        }
        if (cfg.ppo.schedule == "adaptive" && std::isfinite(kl_v)) {
          if (kl_v > 2.0 * cfg.ppo.desired_kl)
            lr = std::max(1e-5, lr / 1.5);
          else if (kl_v < 0.5 * cfg.ppo.desired_kl && kl_v > 0.0)
            lr = std::min(1e-2, lr * 1.5);
          for (auto& g : opt->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
        }
        opt->zero_grad();
        loss.backward();
        bool grads_ok = true;
        for (const auto& p : ac->parameters())
          if (p.grad().defined() && !torch::isfinite(p.grad()).all().item<bool>()) grads_ok = false;
        if (!grads_ok) {
          warn("non-finite PPO gradient: step skipped");
          opt->zero_grad();
          continue;
        }
        torch::nn::utils::clip_grad_norm_(ac->parameters(), cfg.ppo.max_grad_norm);
        opt->step();
        sp += surr.item<double>();
        sv += vloss.item<double>();
        se += entropy.item<double>();
        sk += kl_v;
        ++count;
      }
    }
    ac->eval();
    const double c = count > 0 ? count : 1;
    double mean_std;
    {
      torch::NoGradGuard ng;
      mean_std = ac->log_std.exp().mean().item<double>();
    }
    return {sp / c, sv / c, se / c, sk / c, lr, mean_std};
  }

  /// Discriminator steps: per branch, reference windows (unweighted) and replayed policy windows
  /// weighted by the library's gated_policy_weights (Eq. 5), plus the gradient penalty on the
  /// reference inputs. Objective values and dL/dΦ come from unirelo/amp.hpp; torch only back-
  /// propagates them. Returns per branch {mean Φ_ref, mean Φ_pol, loss, gp} (NaN for unused slots).
  /// Runs on its own thread (see iterate): uses only its generator, the replay buffer, the
  /// reference source and the discriminators; non-finite steps are counted, not warned.
  std::array<double, 12> disc_update(std::uint64_t seed, int& skipped) {
    Rng drng(seed);
    std::array<double, 12> out;
    out.fill(std::nan(""));
    if (replay.size() == 0 || cfg.amp.updates == 0) return out;
    const int B = cfg.amp.batch;
    std::vector<int> idx;
    std::vector<float> ref, pol, alpha(static_cast<std::size_t>(B)), w(static_cast<std::size_t>(B));
    std::vector<float> g_ref(static_cast<std::size_t>(B)), g_pol(static_cast<std::size_t>(B));
    for (int i = 0; i < 3; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int H = horizon[ui];
      if (H == 0) continue;
      double s_ref = 0, s_pol = 0, s_loss = 0, s_gp = 0;
      int ok = 0;
      for (int u = 0; u < cfg.amp.updates; ++u) {
        ref.resize(static_cast<std::size_t>(B) * H * D);
        pol.resize(static_cast<std::size_t>(B) * H * D);
        refs->sample(H, B, drng.next(), ref.data());
        replay.sample_indices(drng, B, idx);
        for (int k = 0; k < B; ++k) {
          const float* src = replay.window(idx[static_cast<std::size_t>(k)]) + static_cast<std::size_t>(kMaxHorizon - H) * D;
          std::copy(src, src + static_cast<std::ptrdiff_t>(H) * D, pol.begin() + static_cast<std::ptrdiff_t>(k) * H * D);
          alpha[static_cast<std::size_t>(k)] = replay.alpha(idx[static_cast<std::size_t>(k)]);
        }
        unirelo::gated_policy_weights(alpha.data(), B, i, mode, w.data());
        amp_norm.normalize(ref.data(), B * H);
        amp_norm.normalize(pol.data(), B * H);
        auto x_ref = blob(ref.data(), B, H * D).clone().requires_grad_(true);
        auto x_pol = blob(pol.data(), B, H * D);
        auto phi_ref = disc[ui]->forward(x_ref).squeeze(1);
        auto phi_pol = disc[ui]->forward(x_pol).squeeze(1);
        auto grad_in = torch::autograd::grad({phi_ref.sum()}, {x_ref}, {}, /*retain_graph=*/true,
                                             /*create_graph=*/true)[0]
                           .contiguous();
        auto pr = phi_ref.detach().contiguous();
        auto pp = phi_pol.detach().contiguous();
        auto gi = grad_in.detach().contiguous();
        const auto l = unirelo::lsq_discriminator_loss(pr.data_ptr<float>(), B, pp.data_ptr<float>(), w.data(), B,
                                                       g_ref.data(), g_pol.data());
        std::vector<float> d_gp(static_cast<std::size_t>(B) * H * D);
        const float gp = unirelo::gradient_penalty(gi.data_ptr<float>(), B, H * D, static_cast<float>(w_gp), d_gp.data());
        if (!std::isfinite(l.total) || !std::isfinite(gp)) {
          ++skipped;
          continue;
        }
        // Surrogate whose gradient is the library's: Σ (∂L/∂Φ) Φ + Σ (∂L_gp/∂∇Φ) ∇Φ.
        auto surrogate = (blob(g_ref.data(), B, 1).squeeze(1) * phi_ref).sum() +
                         (blob(g_pol.data(), B, 1).squeeze(1) * phi_pol).sum() +
                         (blob(d_gp.data(), B, H * D) * grad_in).sum();
        disc_opt[ui]->zero_grad();
        surrogate.backward();
        disc_opt[ui]->step();
        s_ref += pr.mean().item<double>();
        s_pol += pp.mean().item<double>();
        s_loss += l.total;
        s_gp += gp;
        ++ok;
      }
      if (ok > 0) {
        out[4 * ui + 0] = s_ref / ok;
        out[4 * ui + 1] = s_pol / ok;
        out[4 * ui + 2] = s_loss / ok;
        out[4 * ui + 3] = s_gp / ok;
      }
    }
    return out;
  }
};

}  // namespace trainer

namespace trainer {

Trainer::Trainer(const TrainConfig& config, std::unique_ptr<TrainEnv> env, std::unique_ptr<ReferenceSource> refs,
                 std::unique_ptr<RewardStage> reward)
    : impl_(std::make_unique<Impl>()) {
  UNIRELO_THROW_UNLESS(env && refs && reward, "Trainer needs an env, a reference source and a reward stage");
  impl_->cfg = config;
  impl_->env = std::move(env);
  impl_->refs = std::move(refs);
  impl_->reward = std::move(reward);
  impl_->init();
}
Trainer::~Trainer() = default;
const TrainConfig& Trainer::config() const { return impl_->cfg; }
int Trainer::iteration() const { return impl_->iter; }
std::int64_t Trainer::env_steps() const { return impl_->steps; }
TrainEnv& Trainer::env() { return *impl_->env; }
const std::vector<std::string>& Trainer::log_columns() const { return impl_->columns; }
std::vector<double> Trainer::run_iteration() { return impl_->iterate(); }
Trainer::Timing Trainer::last_timing() const { return impl_->timing; }
long Trainer::nonfinite_events() const { return impl_->nonfinite; }

void Trainer::save_checkpoint(const std::string& path) const { write_checkpoint_file(path, impl_->make_sections()); }
void Trainer::load_checkpoint(const std::string& path) { impl_->load_sections(read_checkpoint_file(path), path); }

EvalSummary Trainer::evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic) {
  return impl_->evaluate(episodes_per_env, seed, stochastic);
}

std::vector<float> Trainer::flat_parameters() const {
  std::vector<float> out;
  auto add = [&out](const torch::nn::Module& m) {
    for (const auto& p : m.parameters()) {
      auto c = p.detach().contiguous();
      out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
  };
  add(*impl_->ac);
  for (int i = 0; i < 3; ++i)
    if (impl_->horizon[static_cast<std::size_t>(i)] != 0) add(*impl_->disc[static_cast<std::size_t>(i)]);
  for (int i = 0; i < impl_->O; ++i) out.push_back(static_cast<float>(impl_->obs_norm.mean(i)));
  return out;
}

std::string Trainer::policy_snapshot() const {
  ByteWriter w;
  w.str(module_bytes(*impl_->ac));
  ByteWriter n;
  impl_->obs_norm.save(n);
  w.str(n.take());
  return w.take();
}

void Trainer::restore_policy(const std::string& snapshot) {
  ByteReader r(snapshot, "policy snapshot");
  const std::string ac = r.str();
  const std::string norm = r.str();
  try {
    module_load(*impl_->ac, ac);
  } catch (const c10::Error& e) {
    throw std::runtime_error(std::string("policy snapshot does not fit the networks: ") + e.what_without_backtrace());
  }
  ByteReader rn(norm, "policy snapshot normalizer");
  impl_->obs_norm.load(rn, impl_->O);
}

std::vector<float> Trainer::act_deterministic(const std::vector<float>& raw_obs) const {
  UNIRELO_THROW_UNLESS(static_cast<int>(raw_obs.size()) == impl_->O, "obs size", raw_obs.size(), "!= obs_dim", impl_->O);
  std::vector<float> x = raw_obs;
  impl_->obs_norm.normalize(x.data(), 1);
  torch::NoGradGuard ng;
  auto mu = impl_->ac->actor->forward(torch::from_blob(x.data(), {1, impl_->O})).contiguous();
  return std::vector<float>(mu.data_ptr<float>(), mu.data_ptr<float>() + mu.numel());
}

TrainConfig checkpoint_config(const std::string& path) {
  const auto s = read_checkpoint_file(path);
  return parse_config(section(s, "config", path), "checkpoint " + path + " config");
}

}  // namespace trainer
