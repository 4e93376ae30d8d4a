// runner.cpp — trial batches on the G1 VecEnv.
#include "runner.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "unirelo/pipeline.hpp"
#include "unirelo/random.hpp"
#include "unirelo/task.hpp"

namespace unirelo::eval {

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  constexpr auto step = unirelo::splitmix64;
  std::uint64_t h = step(a);
  h = step(h ^ b);
  h = step(h ^ c);
  h = step(h ^ d);
  return h;
}

LibStep lib_step(const unirelo::StepSignals<double>& s) {
  // The library's own pipeline (default parameters: the α and margin the trainer uses).
  static const unirelo::PipelineParams<double> params{};
  unirelo::RewardBreakdown<double> r;
  unirelo::evaluate_with_potential(s, 0.0, params, r);
  LibStep out;
  out.margin = r.margin;
  out.alpha = r.alpha;
  return out;
}

unirelo::TrialSample<double> trial_sample(const g1sim::EnvSignals& sig, double margin) {
  unirelo::TrialSample<double> t;
  t.h = sig.h;
  t.o = sig.o;
  t.margin = margin;
  const Eigen::Matrix3d R_WB = sig.quat_WB.toRotationMatrix();
  const auto H = unirelo::heading_frame<double>(sig.n_W, R_WB);
  const Eigen::Vector3d v = unirelo::heading_velocities(H, sig.v_WR, sig.w_WR);
  t.v_x = v.x();
  t.v_y = v.y();
  t.w_z = v.z();
  t.command = sig.command;
  return t;
}

void SeriesAccumulator::init(int num_terrains, int num_steps) {
  steps = num_steps;
  count.assign(static_cast<std::size_t>(num_terrains), std::vector<int>(static_cast<std::size_t>(num_steps), 0));
  const std::vector<double> zero(static_cast<std::size_t>(num_steps), 0.0);
  for (auto* v : {&sum_alpha, &sq_alpha, &sum_tilt, &sq_tilt, &sum_sigma, &sq_sigma})
    v->assign(static_cast<std::size_t>(num_terrains), zero);
}

double local_height_std(const g1sim::VecEnv& env, int e, double cx, double cy, double yaw, const Roi& roi,
                        double spacing) {
  const int nx = std::max(2, static_cast<int>(std::lround(roi.length / spacing)) + 1);
  const int ny = std::max(2, static_cast<int>(std::lround(roi.width / spacing)) + 1);
  const double c = std::cos(yaw), s = std::sin(yaw);
  double sum = 0, sq = 0;
  for (int i = 0; i < nx; ++i) {
    const double u = -0.5 * roi.length + roi.length * i / (nx - 1);
    for (int j = 0; j < ny; ++j) {
      const double w = -0.5 * roi.width + roi.width * j / (ny - 1);
      const double z = env.terrain_height(e, cx + c * u - s * w, cy + s * u + c * w);
      sum += z;
      sq += z * z;
    }
  }
  const double n = static_cast<double>(nx * ny);
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sq / n - mean * mean));
}

g1sim::SimConfig sim_config(const EvalOptions& o, int num_envs, const g1sim::GaitClock& clock) {
  g1sim::SimConfig cfg;
  cfg.gait_clock = clock;
  cfg.physics = g1sim::physics_from_name(o.sim);
  cfg.num_envs = num_envs;
  cfg.num_threads = o.threads;
  cfg.seed = o.base_seed;
  if (!o.model_path.empty()) cfg.model_path = o.model_path;
  // The default template file is optional (standing starts need none); an explicit one must load.
  if (!o.templates_path.empty()) {
    cfg.templates_path = o.templates_path;
  } else if (std::filesystem::exists(g1sim::default_templates_path())) {
    cfg.templates_path = g1sim::default_templates_path();
  }
  cfg.dr.enabled = o.domain_randomization;
  cfg.dr.pushes = o.pushes;
  cfg.episode_seconds = o.horizon_s;
  cfg.log_blowups = o.verbose;
  return cfg;
}

unirelo::Terrain parse_terrain(const std::string& key) {
  for (int k = 0; k < unirelo::kNumTerrains; ++k) {
    const auto t = static_cast<unirelo::Terrain>(k);
    if (key == unirelo::terrain_name(t)) return t;
  }
  throw std::invalid_argument("unknown terrain \"" + key + "\" (flat, gravel, slope10, slope15)");
}

int parse_posture(const std::string& key) {
  if (key == "prone") return 0;
  if (key == "supine") return 1;
  if (key == "side") return 2;
  if (key == "standing") return -1;
  throw std::invalid_argument("unknown posture \"" + key + "\" (prone, supine, side, standing)");
}

namespace {

/// The template pool of (terrain, posture): templates of the posture made on that terrain if any,
/// else of the posture on any terrain; empty for standing starts.
std::vector<int> template_pool(unirelo::Terrain terrain, int posture, const std::string& posture_key,
                               const g1sim::TemplateSet& templates) {
  std::vector<int> same, any;
  if (posture < 0) return any;
  for (int k = 0; k < templates.size(); ++k) {
    if (static_cast<int>(templates[k].posture) != posture) continue;
    any.push_back(k);
    if (templates[k].made_on == terrain) same.push_back(k);
  }
  if (any.empty())
    throw std::invalid_argument("no fallen-pose template with posture \"" + posture_key + "\" (" +
                                std::to_string(templates.size()) + " templates loaded)");
  return same.empty() ? any : same;
}

TrialJob job_from_pool(const EvalOptions& o, const std::vector<int>& pool, int terrain_i, int posture_i, int seed_i,
                       int trial) {
  TrialJob j;
  j.terrain_i = terrain_i;
  j.posture_i = posture_i;
  j.seed_i = seed_i;
  j.trial = trial;
  j.terrain = parse_terrain(o.terrains[static_cast<std::size_t>(terrain_i)]);
  const int posture = parse_posture(o.postures[static_cast<std::size_t>(posture_i)]);
  j.reset_seed = mix_seed(o.base_seed + static_cast<std::uint64_t>(seed_i), static_cast<std::uint64_t>(j.terrain),
                          static_cast<std::uint64_t>(posture + 1), static_cast<std::uint64_t>(trial));
  if (!pool.empty()) j.template_index = pool[j.reset_seed % pool.size()];
  return j;
}

}  // namespace

TrialJob make_job(const EvalOptions& o, const g1sim::TemplateSet& templates, int terrain_i, int posture_i, int seed_i,
                  int trial) {
  UNIRELO_THROW_UNLESS(terrain_i >= 0 && static_cast<std::size_t>(terrain_i) < o.terrains.size() && posture_i >= 0 &&
                           static_cast<std::size_t>(posture_i) < o.postures.size() && seed_i >= 0 && trial >= 0,
                       "job (terrain", terrain_i, "posture", posture_i, "seed", seed_i, "trial", trial, ") out of range");
  const auto ti = static_cast<std::size_t>(terrain_i), pi = static_cast<std::size_t>(posture_i);
  const std::vector<int> pool =
      template_pool(parse_terrain(o.terrains[ti]), parse_posture(o.postures[pi]), o.postures[pi], templates);
  return job_from_pool(o, pool, terrain_i, posture_i, seed_i, trial);
}

std::vector<TrialJob> make_jobs(const EvalOptions& o, const g1sim::TemplateSet& templates) {
  std::vector<TrialJob> jobs;
  for (std::size_t ti = 0; ti < o.terrains.size(); ++ti) {
    const unirelo::Terrain terrain = parse_terrain(o.terrains[ti]);
    for (std::size_t pi = 0; pi < o.postures.size(); ++pi) {
      const std::vector<int> pool = template_pool(terrain, parse_posture(o.postures[pi]), o.postures[pi], templates);
      for (int s = 0; s < o.seeds; ++s)
        for (int k = 0; k < o.trials; ++k)
          jobs.push_back(job_from_pool(o, pool, static_cast<int>(ti), static_cast<int>(pi), s, k));
    }
  }
  return jobs;
}

g1sim::ResetSpec trial_reset_spec(const TrialJob& j, const Eigen::Vector3d& command) {
  g1sim::ResetSpec spec;
  spec.terrain = j.terrain;
  spec.template_index = j.template_index;
  spec.seed = j.reset_seed;
  spec.command = command;
  spec.standalone = true;  // the trial's stream: not its slot in the batch, not the trials before it
  return spec;
}

void act_per_env(Policy& policy, const float* obs, int obs_dim, int n, float* actions) {
  if (obs_dim != policy.obs_dim())
    throw std::invalid_argument("policy " + policy.describe() + " reads " + std::to_string(policy.obs_dim()) +
                                " observation rows but the env gives " + std::to_string(obs_dim) +
                                " (build the env with the policy's gait clock)");
  for (int e = 0; e < n; ++e)
    policy.act(obs + static_cast<std::ptrdiff_t>(e) * obs_dim, 1,
               actions + static_cast<std::ptrdiff_t>(e) * g1sim::kNumJoints);
}

std::vector<TrialOutcome> run_trials(Policy& policy, bool command_protocol, const std::vector<TrialJob>& jobs,
                                     const EvalOptions& o, SeriesAccumulator* series, int* blowups,
                                     TrialObserver* observer) {
  std::vector<TrialOutcome> out;
  if (jobs.empty()) return out;
  const int n_env = std::max(1, std::min<int>(o.batch_envs, static_cast<int>(jobs.size())));
  g1sim::VecEnv env(sim_config(o, n_env, policy.gait_clock()));
  const double dt = env.config().dt * env.config().decimation;
  const int steps = std::max(1, static_cast<int>(std::lround(o.horizon_s / dt)));
  if (series && series->steps != steps) series->init(static_cast<int>(o.terrains.size()), steps);
  const Eigen::Vector3d command = command_protocol ? Eigen::Vector3d(o.forward_cmd, o.lateral_cmd, o.yaw_cmd) : Eigen::Vector3d::Zero();
  const Roi roi;

  std::vector<float> actions(static_cast<std::size_t>(g1sim::kNumJoints) * n_env, 0.0f);
  std::vector<unirelo::TrialTracker<double>> trackers(static_cast<std::size_t>(n_env),
                                                      unirelo::TrialTracker<double>(dt, o.upright, o.tracking));
  std::vector<char> dead(static_cast<std::size_t>(n_env));
  int total_blowups = 0;

  for (std::size_t start = 0; start < jobs.size(); start += static_cast<std::size_t>(n_env)) {
    const int count = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(n_env), jobs.size() - start));
    for (int e = 0; e < n_env; ++e) {
      g1sim::ResetSpec spec;
      if (e < count) {
        spec = trial_reset_spec(jobs[start + static_cast<std::size_t>(e)], command);
      } else {
        spec.seed = mix_seed(o.base_seed, 0xfeedu, static_cast<std::uint64_t>(e));  // idle filler env
      }
      env.reset(e, spec);
      trackers[static_cast<std::size_t>(e)].reset();
      dead[static_cast<std::size_t>(e)] = 0;
    }
    if (observer)
      for (int e = 0; e < count; ++e) observer->on_step(start + static_cast<std::size_t>(e), 0, env, e);
    for (int k = 0; k < steps; ++k) {
      act_per_env(policy, env.observations(), env.obs_dim(), n_env, actions.data());
      env.step(actions.data());
      for (int e = 0; e < count; ++e) {
        if (dead[static_cast<std::size_t>(e)]) continue;
        if (env.blew_up(e)) {
          dead[static_cast<std::size_t>(e)] = 1;
          ++total_blowups;
          continue;
        }
        const g1sim::EnvSignals& sig = env.signals(e);
        const LibStep ls = lib_step(sig.lib);
        trackers[static_cast<std::size_t>(e)].step(trial_sample(sig, ls.margin));
        if (observer) observer->on_step(start + static_cast<std::size_t>(e), k + 1, env, e);
        if (series) {
          const auto ti = static_cast<std::size_t>(jobs[start + static_cast<std::size_t>(e)].terrain_i);
          const auto ks = static_cast<std::size_t>(k);
          const double tilt = sig.g_b.head<2>().norm();
          const Eigen::Vector3d x_B = sig.quat_WB * Eigen::Vector3d::UnitX();
          const double yaw = std::atan2(x_B.y(), x_B.x());
          const Eigen::Vector3d mid = 0.5 * (sig.p_WK[static_cast<int>(g1sim::KeyBody::kLeftFoot)] +
                                             sig.p_WK[static_cast<int>(g1sim::KeyBody::kRightFoot)]);
          const double sigma = local_height_std(env, e, mid.x(), mid.y(), yaw, roi, 0.1);
          ++series->count[ti][ks];
          series->sum_alpha[ti][ks] += ls.alpha;
          series->sq_alpha[ti][ks] += ls.alpha * ls.alpha;
          series->sum_tilt[ti][ks] += tilt;
          series->sq_tilt[ti][ks] += tilt * tilt;
          series->sum_sigma[ti][ks] += sigma;
          series->sq_sigma[ti][ks] += sigma * sigma;
        }
      }
    }
    for (int e = 0; e < count; ++e) {
      TrialOutcome r;
      r.job = jobs[start + static_cast<std::size_t>(e)];
      r.result = trackers[static_cast<std::size_t>(e)].result();
      r.blew_up = dead[static_cast<std::size_t>(e)] != 0;
      if (observer) observer->on_trial_end(start + static_cast<std::size_t>(e), r);
      out.push_back(r);
    }
  }
  if (blowups) *blowups += total_blowups;
  return out;
}

}  // namespace unirelo::eval
