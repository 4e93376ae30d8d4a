// trainer_io.cpp — the runner's checkpoint sections (each room saves its own), the exported policy
// bytes, and the public Trainer methods that forward to the runner.
#include <torch/torch.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "runner.hpp"

namespace trainer {

std::string Trainer::Impl::policy_bytes() const {
  ByteWriter w;
  w.pod(obs_dim);
  w.pod(action_dim);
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
  std::vector<float> mean(static_cast<std::size_t>(obs_dim)), denom(static_cast<std::size_t>(obs_dim));
  for (int i = 0; i < obs_dim; ++i) {
    mean[static_cast<std::size_t>(i)] = static_cast<float>(obs_norm.mean(i));
    denom[static_cast<std::size_t>(i)] = static_cast<float>(obs_norm.stddev(i) + RunningNorm::kEps);
  }
  w.vec(mean);
  w.vec(denom);
  w.pod(RunningNorm::kClip);
  return w.take();
}

namespace {
/// First int of a layout-2 state section. Layout 1 (older checkpoints) began with the iteration,
/// which is never negative, and stored the wall clock after the step count; layout 2 stores no
/// clock, so two identical runs write identical bytes (the resumed wall_s comes from the log).
constexpr int kStateLayout2 = -2;
}  // namespace

std::string Trainer::Impl::state_bytes() const {
  ByteWriter w;
  w.pod(kStateLayout2);
  w.pod(iter);
  w.pod(steps);
  w.pod(dp ? nonfinite_logged : nonfinite);
  w.pod(blowups_seen);
  w.pod(ppo->lr());
  log.save(w);
  for (const auto& ep : episodes) {
    w.pod(ep.ret);
    w.pod(ep.len);
    w.pod(static_cast<int>(ep.start.kind));
    w.pod(ep.start.cell.template_index);
    w.pod(ep.start.cell.terrain_index);
    w.pod(ep.start.request.template_index);
    w.pod(ep.start.request.clip);
    w.vec(ep.ho);
  }
  for (auto x : rng.state()) w.pod(x);
  assist.save(w);
  return w.take();
}

void Trainer::Impl::load_state_bytes(const std::string& bytes, const std::string& path, bool restore_episodes,
                                     int saved_envs) {
  ByteReader r(bytes, "checkpoint " + path + " section 'state'");
  const int first = r.pod<int>();
  const bool layout1 = first != kStateLayout2;
  const int it = layout1 ? first : r.pod<int>();
  if (it < 0 || it > 100000000) r.fail("iteration " + std::to_string(it) + " outside [0, 100000000]");
  const auto st_steps = r.pod<std::int64_t>();
  if (st_steps < 0) r.fail("env step count " + std::to_string(st_steps) + " is negative");
  if (layout1) (void)r.finite("wall clock");  // not restored: see kStateLayout2
  const long nf = r.pod<long>(), bs = r.pod<long>();
  if (nf < 0 || bs < 0) r.fail("event counters " + std::to_string(nf) + ", " + std::to_string(bs) + " are negative");
  const double lr = r.finite("learning rate");
  if (!(lr > 0 && lr <= 1)) r.fail("learning rate " + std::to_string(lr) + " outside (0, 1]");
  iter = it;
  steps = st_steps;
  wall = 0;
  nonfinite = nf;
  blowups_seen = bs;
  log.load(r);
  std::vector<Episode> eps(static_cast<std::size_t>(saved_envs));
  for (auto& ep : eps) {
    ep.ret = r.finite("episode return");
    ep.len = r.pod<int>();
    const int kind = r.pod<int>();
    ep.start.cell.template_index = r.pod<int>();
    ep.start.cell.terrain_index = r.pod<int>();
    ep.start.request.template_index = r.pod<int>();
    ep.start.request.clip = r.pod<int>();
    ep.ho = r.vec<double>();
    if (kind < 0 || kind > 3 || ep.len < 0 || ep.start.request.template_index < -1 ||
        ep.start.request.template_index >= env->num_templates() || ep.start.cell.template_index < 0 ||
        ep.start.cell.template_index >= env->num_templates() || ep.start.cell.terrain_index < 0 ||
        ep.start.cell.terrain_index >= saved_terrains)
      r.fail("episode state out of range (kind " + std::to_string(kind) + ", length " + std::to_string(ep.len) +
             ", template " + std::to_string(ep.start.cell.template_index) + ", terrain " +
             std::to_string(ep.start.cell.terrain_index) + ")");
    ep.start.kind = static_cast<StartKind>(kind);
  }
  Rng::State st;
  for (auto& x : st) x = r.pod<std::uint64_t>();
  assist.load(r);
  if (!r.done()) r.fail("trailing bytes");
  if (cfg.assist.rearm > 0) {  // one-shot: applied to this load, then gone from the saved config
    assist.rearm(cfg.assist.rearm);
    cfg.assist.rearm = 0;
  }
  rng.set_state(st);
  if (rank > 0 && !own_local) rng = Rng(rank_seed(st[0] ^ st[1] ^ st[2] ^ st[3], rank));  // the saved stream is rank 0's
  if (dp) {  // rank 0 saved the job-wide count; the other ranks count anew
    nonfinite_logged = nonfinite;
    if (rank > 0) nonfinite = 0;
  }
  // A fixed schedule's rate is the config's (so `resume --set ppo.lr=...` takes effect); an adaptive
  // schedule continues from the rate it had reached.
  ppo->set_lr(cfg.ppo.schedule == "fixed" ? cfg.ppo.lr : lr);
  if (!restore_episodes) {
    for (int e = 0; e < num_envs; ++e) restart(e);
    return;
  }
  episodes = eps;
  for (int e = 0; e < num_envs; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    tracker[ue].reset();
    for (std::size_t k = 0; k + 1 < episodes[ue].ho.size(); k += 2) {
      unirelo::TrialSample<double> ts;
      ts.h = episodes[ue].ho[k];
      ts.o = episodes[ue].ho[k + 1];
      tracker[ue].step(ts);
    }
  }
}

namespace {
std::string join_names(const std::vector<std::string>& v) {
  std::string t;
  for (const auto& x : v) t += (t.empty() ? "" : ", ") + x;
  return t;
}
std::int64_t nonfinite_count(const torch::Tensor& t) {
  return t.is_floating_point() && t.numel() > 0 ? (~torch::isfinite(t.detach())).sum().item<std::int64_t>() : 0;
}
std::string list_text(const std::vector<int>& v) {
  std::string t;
  for (int x : v) t += std::to_string(x) + " ";
  return t;
}
std::vector<int> dims_of(const Trainer::Impl& m) {
  // num_envs counts the whole job (data parallel: every rank's envs)
  return {m.num_envs * m.ranks, m.obs_dim, m.action_dim, m.amp_dim, m.steps_per_env, static_cast<int>(m.cfg.variant),
          m.amp->horizon(0), m.amp->horizon(1), m.amp->horizon(2), m.starts->sampler().num_templates(),
          m.starts->sampler().num_terrains(), m.critic_dim};
}
}  // namespace

// Loaded numbers are checked at load: a NaN weight with a valid checksum would otherwise resume
// and never learn (every update non-finite).
void Trainer::Impl::refuse_nonfinite_networks(const std::string& path) const {
  auto refuse = [&](const char* sec, const std::string& name, std::int64_t bad, std::int64_t n) {
    throw std::runtime_error("checkpoint " + path + ": section '" + sec + "': " + name + " holds " + std::to_string(bad) +
                             " non-finite value(s) (NaN or inf) of " + std::to_string(n) +
                             "; the checkpoint cannot be resumed or exported");
  };
  for (const auto& p : ac->named_parameters(true))
    if (const auto bad = nonfinite_count(p.value()); bad > 0) refuse("actor_critic", "parameter '" + p.key() + "'", bad, p.value().numel());
  std::vector<float> disc;
  amp->append_parameters(disc);
  std::int64_t bad = 0;
  for (const float v : disc) bad += std::isfinite(v) ? 0 : 1;
  if (bad > 0) refuse("disc*", "the discriminator parameters", bad, static_cast<std::int64_t>(disc.size()));
}

Sections Trainer::Impl::make_sections() const {
  Sections s;
  s["config"] = to_yaml(cfg);
  ByteWriter d;
  for (int v : dims_of(*this)) d.pod(v);
  s["dims"] = d.take();
  s["actor_critic"] = module_bytes(*ac);
  s["optimizer"] = ppo->optimizer_bytes();
  amp->save(s, cfg.run.checkpoint_replay);
  ByteWriter n1;
  obs_norm.save(n1);
  s["obs_norm"] = n1.take();
  if (privileged) {
    ByteWriter n2;
    critic_norm.save(n2);
    s["critic_norm"] = n2.take();
  }
  if (dp) {  // who wrote it: per-process sections (episodes, env state, AMP history) are rank 0's
    ByteWriter p;
    p.pod(ranks);
    p.pod(num_envs);
    s["parallel"] = p.take();
    add_peer_sections(s);
  }
  s["start"] = starts->save();
  s["state"] = state_bytes();
  s["reward_state"] = reward->save_state();
  std::string env_state;
  s["env_state_valid"] = env->save_state(&env_state) ? "1" : "0";
  s["env_state"] = env_state;
  s["metadata"] = env->policy_metadata_json();
  ByteWriter sc;
  sc.pod(schedule_clock.delay);
  sc.pod(schedule_clock.gates_passed);
  sc.pod(schedule_clock.waiting);
  s["schedule_clock"] = sc.take();
  return s;
}

void Trainer::Impl::load_sections(const Sections& s, const std::string& path) {
  int saved_envs = num_envs * ranks;  // envs per process of the writer (a serial one: all)
  saved_terrains = starts->sampler().num_terrains();
  if (const auto it = s.find("parallel"); it != s.end()) {
    ByteReader r(it->second, "checkpoint " + path + " section 'parallel'");
    const int writer_ranks = r.pod<int>();
    saved_envs = r.pod<int>();
    if (!r.done() || writer_ranks < 1 || saved_envs < 1) r.fail("malformed");
  }
  // Per-process state (episodes, physics, AMP windows) comes back with the same envs per process:
  // rank 0's always, another rank's when the checkpoint holds its own (own_view, sync.cpp);
  // elsewhere envs start new episodes. The learning state is restored on every rank alike.
  const bool restore_local = (rank == 0 || own_local) && saved_envs == num_envs;
  {  // dimensions first: a mismatch is reported by name
    ByteReader r(section(s, "dims", path), "checkpoint " + path + " section 'dims'");
    const char* names[] = {"num_envs",     "obs_dim",     "action_dim",    "amp_dim",      "steps_per_env", "variant",
                           "horizon_frame", "horizon_seq", "horizon_gait", "num_templates", "num_terrains", "critic_obs_dim"};
    const auto mine = dims_of(*this);
    for (std::size_t k = 0; k < mine.size(); ++k) {
      const int v = r.pod<int>();
      // A different terrain set (env.terrains) changes no network: only the TPP sampler, whose
      // statistics are per (template, terrain) cell, starts afresh.
      if (v != mine[k] && std::string(names[k]) == "num_terrains" && v >= 1) {
        saved_terrains = v;
        continue;
      }
      if (v != mine[k])
        throw std::runtime_error("checkpoint " + path + ": " + names[k] + " is " + std::to_string(v) +
                                 " in the checkpoint but " + std::to_string(mine[k]) + " in this run");
    }
  }
  const TrainConfig stored = parse_config(section(s, "config", path), "checkpoint " + path + " config");
  // Another terrain set of the same size ([flat] -> [gravel]) is another set too: the sampler's
  // cells are per terrain, so its statistics are compared by name, not by count.
  const bool terrain_names_changed = stored.env.terrains != cfg.env.terrains;
  {  // network shapes: compare the structural config keys
    const std::pair<const char*, std::pair<std::string, std::string>> checks[] = {
        {"policy.actor_hidden", {list_text(stored.policy.actor_hidden), list_text(cfg.policy.actor_hidden)}},
        {"policy.critic_hidden", {list_text(stored.policy.critic_hidden), list_text(cfg.policy.critic_hidden)}},
        {"amp.disc_hidden", {list_text(stored.amp.disc_hidden), list_text(cfg.amp.disc_hidden)}},
        {"amp.replay_capacity", {std::to_string(stored.amp.replay_capacity), std::to_string(cfg.amp.replay_capacity)}}};
    for (const auto& [key, vals] : checks)
      if (vals.first != vals.second)
        throw std::runtime_error("checkpoint " + path + ": " + key + " is [" + vals.first + "] in the checkpoint but [" +
                                 vals.second + "] in this run");
  }
  try {
    module_load(*ac, section(s, "actor_critic", path));
    ppo->load_optimizer(section(s, "optimizer", path));
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path + ": network/optimizer state does not load: " + e.what_without_backtrace());
  }
  // A lean checkpoint carries no AMP history: the envs then start new episodes (their AMP windows
  // would not match the restored episodes).
  const bool has_history = s.count("amp_history") > 0;
  amp->load(s, path, saved_envs == num_envs && has_history);
  refuse_nonfinite_networks(path);
  ByteReader r1(section(s, "obs_norm", path), "checkpoint " + path + " section 'obs_norm'");
  obs_norm.load(r1, obs_dim);
  if (privileged) {
    ByteReader r2(section(s, "critic_norm", path), "checkpoint " + path + " section 'critic_norm'");
    critic_norm.load(r2, critic_dim);
  }
  const bool terrains_changed = saved_terrains != starts->sampler().num_terrains() || terrain_names_changed;
  starts->load(section(s, "start", path), "checkpoint " + path, terrains_changed);
  if (rank == 0 && terrains_changed)
    std::fprintf(stderr, "[unirelo] note: the checkpoint was trained on terrains [%s], this run has [%s]: the TPP "
                         "sampler starts afresh and every env starts a new episode (the networks are restored exactly)\n",
                 join_names(stored.env.terrains).c_str(), join_names(cfg.env.terrains).c_str());
  if (restore_local) reward->load_state(section(s, "reward_state", path));
  bool env_ok = false;
  if (restore_local && has_history && !terrains_changed && section(s, "env_state_valid", path) == "1")
    env_ok = env->load_state(section(s, "env_state", path));
  if (rank == 0 && restore_local && !has_history)
    std::fprintf(stderr, "[unirelo] note: a lean checkpoint keeps no AMP history; every env starts a new episode on "
                         "resume (learning state is restored exactly)\n");
  else if (rank == 0 && restore_local && !env_ok)
    std::fprintf(stderr, "[unirelo] note: this environment cannot restore its physics state; every env starts a "
                         "new episode on resume (learning state is restored exactly)\n");
  if (rank == 0 && saved_envs != num_envs)
    std::fprintf(stderr, "[unirelo] note: the checkpoint was written with %d envs per process, this run has %d; every "
                         "env starts a new episode (learning state is restored exactly)\n", saved_envs, num_envs);
  load_state_bytes(section(s, "state", path), path, env_ok, saved_envs);
  schedule_clock = ScheduleClock{};  // checkpoints written before the recipe's gates have none: no wait
  if (const auto it = s.find("schedule_clock"); it != s.end()) {
    ByteReader r(it->second, "checkpoint " + path + " section 'schedule_clock'");
    schedule_clock.delay = r.pod<std::int64_t>();
    schedule_clock.gates_passed = r.pod<int>();
    schedule_clock.waiting = r.pod<std::int64_t>();
    if (!r.done() || schedule_clock.delay < 0 || schedule_clock.gates_passed < 0 || schedule_clock.waiting < 0 ||
        schedule_clock.delay > steps || schedule_clock.waiting > schedule_clock.delay)
      r.fail("out of range (delay " + std::to_string(schedule_clock.delay) + ", gates " +
             std::to_string(schedule_clock.gates_passed) + ", waiting " + std::to_string(schedule_clock.waiting) +
             ", env steps " + std::to_string(steps) + ")");
  }
}

// -------------------------------------------------------------------------------------------------
// Trainer
// -------------------------------------------------------------------------------------------------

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
const ScheduleClock& Trainer::schedule_clock() const { return impl_->schedule_clock; }
void Trainer::set_schedule_clock(const ScheduleClock& clock) { impl_->schedule_clock = clock; }
TrainEnv& Trainer::env() { return *impl_->env; }
const std::vector<std::string>& Trainer::log_columns() const { return impl_->columns; }
std::vector<double> Trainer::run_iteration() { return impl_->iterate(); }
Trainer::Timing Trainer::last_timing() const { return impl_->timing; }
long Trainer::nonfinite_events() const { return impl_->nonfinite; }
std::vector<Trainer::BranchSeparation> Trainer::amp_separation(int count) const {
  static constexpr std::array<const char*, 3> kBranch{"frame", "seq", "gait"};
  // A seed of the report's own (salted run seed and iteration): no draw from the training stream.
  const std::uint64_t seed =
      unirelo::splitmix64_mix(impl_->cfg.run.seed ^ (0xA5E9ull << 32) ^ static_cast<std::uint64_t>(impl_->iter));
  const auto per_branch = impl_->amp->separation(*impl_->refs, seed, count);
  std::vector<BranchSeparation> out;
  for (std::size_t i = 0; i < per_branch.size(); ++i)
    if (!per_branch[i].empty()) out.push_back({kBranch[i], per_branch[i]});
  return out;
}
void Trainer::set_observer(StepObserver observer) { impl_->observer = std::move(observer); }
void Trainer::set_gradient_reducer(GradientHook hook) {
  impl_->ppo->set_gradient_reducer(hook);
  impl_->amp->set_gradient_reducer(hook);
}

EvalSummary Trainer::evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic) {
  return impl_->evaluate(episodes_per_env, seed, stochastic);
}

std::vector<float> Trainer::flat_parameters() const {
  std::vector<float> out;
  for (const auto& p : impl_->ac->parameters()) {
    auto c = p.detach().contiguous();
    out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
  impl_->amp->append_parameters(out);
  for (int i = 0; i < impl_->obs_dim; ++i) out.push_back(static_cast<float>(impl_->obs_norm.mean(i)));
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
  impl_->obs_norm.load(rn, impl_->obs_dim);
}

std::vector<float> Trainer::act_deterministic(const std::vector<float>& raw_obs) const {
  UNIRELO_THROW_UNLESS(static_cast<int>(raw_obs.size()) == impl_->obs_dim, "obs size", raw_obs.size(), "!= obs_dim",
                       impl_->obs_dim);
  std::vector<float> x = raw_obs;
  impl_->obs_norm.normalize(x.data(), 1);
  torch::NoGradGuard ng;
  auto mu = impl_->ac->actor->forward(torch::from_blob(x.data(), {1, impl_->obs_dim})).contiguous();
  return std::vector<float>(mu.data_ptr<float>(), mu.data_ptr<float>() + mu.numel());
}

TrainConfig checkpoint_config(const std::string& path) {
  const auto s = read_checkpoint_file(path);
  return parse_config(section(s, "config", path), "checkpoint " + path + " config");
}

}  // namespace trainer
