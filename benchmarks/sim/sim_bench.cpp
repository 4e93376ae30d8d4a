// sim_bench.cpp — control steps per second of the Bullet G1 (4 physics substeps each): lying and
// standing on every terrain, 1 → 2 thread scaling, the cost of signal extraction, and side-by-side
// ratios of solver and contact settings.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "g1sim/g1sim.hpp"

namespace {

using g1sim::kNumJoints;
using unirelo::Terrain;

g1sim::SimConfig sim_bench_config(int envs, int threads) {
  g1sim::SimConfig c;
  c.num_envs = envs;
  c.num_threads = threads;
  c.dr.enabled = false;
  c.log_blowups = false;
  c.templates_path = g1sim::default_templates_path();
  return c;
}

// Holds every env in a prone template pose (index of the first prone template made on flat).
int sim_bench_lying_template(const g1sim::VecEnv& env) {
  for (int i = 0; i < env.templates().size(); ++i)
    if (env.templates()[i].posture == g1sim::Posture::kProne) return i;
  return 0;
}

void sim_bench_hold(const g1sim::VecEnv& env, std::vector<float>& a) {
  const g1sim::JointArray qd = g1sim::default_pose();
  for (int i = 0; i < env.num_envs(); ++i) {
    const int t = env.signals(i).template_index;
    for (int j = 0; j < kNumJoints; ++j) {
      const double target = t >= 0 ? env.templates()[t].q[static_cast<std::size_t>(j)] : qd[static_cast<std::size_t>(j)];
      a[static_cast<std::size_t>(i * kNumJoints + j)] = static_cast<float>((target - qd[static_cast<std::size_t>(j)]) / 0.25);
    }
  }
}

// Ankle-strategy standing controller (as in the tests) so the standing G1 stays standing.
void sim_bench_balance(const g1sim::VecEnv& env, Terrain xi, std::vector<float>& a) {
  const g1sim::JointArray q = g1sim::standing_pose(xi, 0), qd = g1sim::default_pose();
  for (int i = 0; i < env.num_envs(); ++i) {
    const auto& s = env.signals(i);
    Eigen::Vector3d sole = Eigen::Vector3d::Zero();
    for (const auto& c : s.p_WFc) sole += c / 8.0;
    float* ai = a.data() + static_cast<std::size_t>(i) * kNumJoints;
    for (int j = 0; j < kNumJoints; ++j) ai[j] = static_cast<float>((q[static_cast<std::size_t>(j)] - qd[static_cast<std::size_t>(j)]) / 0.25);
    for (int j : {4, 10}) ai[j] += static_cast<float>((15 * (s.p_WC.x() - sole.x()) + 4.5 * s.v_WC.x()) / 0.25);
    for (int j : {5, 11}) ai[j] += static_cast<float>((-15 * (s.p_WC.y() - sole.y()) - 4.5 * s.v_WC.y()) / 0.25);
  }
}

void sim_bench_reset(g1sim::VecEnv& env, Terrain xi, bool lying) {
  g1sim::ResetSpec spec;
  spec.terrain = xi;
  spec.template_index = lying ? sim_bench_lying_template(env) : -1;
  env.reset_all(spec);
}

void sim_bench_run(benchmark::State& state, Terrain xi, bool lying, int envs, int threads,
                   const g1sim::SimConfig* custom = nullptr) {
  g1sim::VecEnv env(custom ? *custom : sim_bench_config(envs, threads));
  sim_bench_reset(env, xi, lying);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * envs));
  // Warm up 0.5 s so the lying robot has settled into contact.
  for (int k = 0; k < 25; ++k) {
    lying ? sim_bench_hold(env, a) : sim_bench_balance(env, xi, a);
    env.step(a.data());
  }
  env.set_timing(true);
  const double phys0 = env.physics_seconds(), sig0 = env.signals_seconds();
  long steps = 0;
  for (auto _ : state) {
    lying ? sim_bench_hold(env, a) : sim_bench_balance(env, xi, a);
    env.step(a.data());
    benchmark::DoNotOptimize(env.observations());
    ++steps;
    if (!lying && steps % 250 == 0) {  // keep it standing: re-stand every 5 s
      state.PauseTiming();
      sim_bench_reset(env, xi, false);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(steps * envs);  // env control steps
  const double phys = env.physics_seconds() - phys0, sig = env.signals_seconds() - sig0;
  state.counters["signal_fraction"] = sig / std::max(1e-12, phys + sig);
  state.counters["contacts_env0"] = env.signals(0).num_contact_points;
  state.counters["fallen_env0"] = env.signals(0).fallen ? 1 : 0;
  state.counters["blowups"] = env.blowups();
}

void BM_sim_lying(benchmark::State& state) {
  sim_bench_run(state, static_cast<Terrain>(state.range(0)), true, 1, 1);
  state.SetLabel(unirelo::terrain_name(static_cast<Terrain>(state.range(0))));
}
void BM_sim_standing(benchmark::State& state) {
  sim_bench_run(state, static_cast<Terrain>(state.range(0)), false, 1, 1);
  state.SetLabel(unirelo::terrain_name(static_cast<Terrain>(state.range(0))));
}
// Thread scaling: 8 lying envs on flat, 1 or 2 worker threads; compare items_per_second.
void BM_sim_lying_threads(benchmark::State& state) {
  sim_bench_run(state, Terrain::kFlat, true, 8, static_cast<int>(state.range(0)));
}

// Solver settings, lying on flat: arg0 = iterations, arg1 = joint-limit warm starting (0/1).
// {10, 0} is Bullet's default (our setting until the solver review), {5, 1} the current default.
void BM_sim_lying_solver(benchmark::State& state) {
  g1sim::SimConfig c = sim_bench_config(1, 1);
  c.bullet.solver_iterations = static_cast<int>(state.range(0));
  c.bullet.articulated_warmstart = state.range(1) != 0;
  sim_bench_run(state, Terrain::kFlat, true, 1, 1, &c);
}

// Contact-row setup, lying on flat: arg0 = 0 Bullet's articulated-body pass per row, 1 the factored
// mass matrix (SimConfig::bullet.factored_contacts, the default).
void BM_sim_lying_contacts(benchmark::State& state) {
  g1sim::SimConfig c = sim_bench_config(1, 1);
  c.bullet.factored_contacts = state.range(0) != 0;
  sim_bench_run(state, Terrain::kFlat, true, 1, 1, &c);
}

// Gravel contacts, one env: arg0 = 0 Bullet's convex–concave path (GJK/EPA per triangle), 1 the analytic
// algorithm (SimConfig::bullet.analytic_gravel, the default); arg1 = 1 lying, 0 standing.
void BM_sim_gravel_contacts(benchmark::State& state) {
  g1sim::SimConfig c = sim_bench_config(1, 1);
  c.bullet.analytic_gravel = state.range(0) != 0;
  sim_bench_run(state, Terrain::kGravel, state.range(1) != 0, 1, 1, &c);
}

// Both gravel contact paths stepped in alternation (25 control steps per turn, one env each, the same
// field and start), so the machine's drift cancels; arg0 = 1 lying, 0 standing. Counter
// `analytic_speedup` = Bullet path's time per control step / the analytic path's.
void BM_sim_gravel_ratio(benchmark::State& state) {
  const bool lying = state.range(0) != 0;
  g1sim::SimConfig cb = sim_bench_config(1, 1), ca = sim_bench_config(1, 1);
  cb.bullet.analytic_gravel = false;
  ca.bullet.analytic_gravel = true;
  g1sim::VecEnv bullet(cb), analytic(ca);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints));
  auto advance = [&](g1sim::VecEnv& env, int n) {
    for (int k = 0; k < n; ++k) {
      lying ? sim_bench_hold(env, a) : sim_bench_balance(env, Terrain::kGravel, a);
      env.step(a.data());
    }
  };
  for (g1sim::VecEnv* env : {&bullet, &analytic}) {
    sim_bench_reset(*env, Terrain::kGravel, lying);
    advance(*env, 25);
  }
  using clock = std::chrono::steady_clock;
  double tb = 0, ta = 0;
  long steps = 0;
  for (auto _ : state) {
    for (g1sim::VecEnv* env : {&bullet, &analytic}) {
      const auto t0 = clock::now();
      advance(*env, 25);
      (env == &bullet ? tb : ta) += std::chrono::duration<double>(clock::now() - t0).count();
    }
    steps += 25;
    if (!lying && steps % 250 == 0) {
      state.PauseTiming();
      sim_bench_reset(bullet, Terrain::kGravel, false);
      sim_bench_reset(analytic, Terrain::kGravel, false);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(2 * steps);
  state.counters["analytic_speedup"] = tb / std::max(1e-12, ta);
  state.counters["steps_per_s_bullet"] = steps / std::max(1e-12, tb);
  state.counters["steps_per_s_analytic"] = steps / std::max(1e-12, ta);
  state.counters["contacts_bullet"] = bullet.signals(0).num_contact_points;
  state.counters["contacts_analytic"] = analytic.signals(0).num_contact_points;
  state.SetLabel(lying ? "lying" : "standing");
}

// Bullet's full step against the step without its idle work (SimConfig::bullet.skip_motion_prediction
// and cull_separated_pairs off / on; the same trajectory bit for bit) on flat, one env each, stepped
// in alternation (25 control steps per turn) so the machine's drift cancels; arg0 = 1 lying, 0
// standing. Counter `idle_speedup` = the full step's time per control step / the lean step's.
void BM_sim_idle_ratio(benchmark::State& state) {
  const bool lying = state.range(0) != 0;
  g1sim::SimConfig cf = sim_bench_config(1, 1), cl = sim_bench_config(1, 1);
  cf.bullet.skip_motion_prediction = cf.bullet.cull_separated_pairs = false;
  g1sim::VecEnv full(cf), lean(cl);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints));
  for (g1sim::VecEnv* env : {&full, &lean}) sim_bench_reset(*env, Terrain::kFlat, lying);
  using clock = std::chrono::steady_clock;
  double tf = 0, tl = 0;
  long steps = 0;
  for (auto _ : state) {
    for (g1sim::VecEnv* env : {&full, &lean}) {
      const auto t0 = clock::now();
      for (int k = 0; k < 25; ++k) {
        lying ? sim_bench_hold(*env, a) : sim_bench_balance(*env, Terrain::kFlat, a);
        env->step(a.data());
      }
      (env == &full ? tf : tl) += std::chrono::duration<double>(clock::now() - t0).count();
    }
    steps += 25;
    if (!lying && steps % 250 == 0) {
      state.PauseTiming();
      for (g1sim::VecEnv* env : {&full, &lean}) sim_bench_reset(*env, Terrain::kFlat, false);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(2 * steps);
  state.counters["idle_speedup"] = tf / std::max(1e-12, tl);
  state.counters["steps_per_s_full"] = steps / std::max(1e-12, tf);
  state.counters["steps_per_s_lean"] = steps / std::max(1e-12, tl);
  state.SetLabel(lying ? "lying" : "standing");
}

// 1 → 2 thread scaling measured so that drift of the machine's speed cancels: two vectors of 8 lying
// envs (1 and 2 worker threads) are stepped in alternation, 25 control steps each, inside one
// benchmark; counter `scaling` = (env steps/s with 2 threads) / (env steps/s with 1 thread).
void BM_sim_lying_scaling(benchmark::State& state) {
  g1sim::VecEnv one(sim_bench_config(8, 1)), two(sim_bench_config(8, 2));
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * 8));
  for (g1sim::VecEnv* env : {&one, &two}) {
    sim_bench_reset(*env, Terrain::kFlat, true);
    for (int k = 0; k < 25; ++k) {
      sim_bench_hold(*env, a);
      env->step(a.data());
    }
  }
  using clock = std::chrono::steady_clock;
  double t1 = 0, t2 = 0;
  long steps = 0;
  for (auto _ : state) {
    for (g1sim::VecEnv* env : {&one, &two}) {
      const auto t0 = clock::now();
      for (int k = 0; k < 25; ++k) {
        sim_bench_hold(*env, a);
        env->step(a.data());
      }
      (env == &one ? t1 : t2) += std::chrono::duration<double>(clock::now() - t0).count();
    }
    steps += 25;
  }
  state.SetItemsProcessed(2 * steps * 8);
  state.counters["scaling"] = t1 / std::max(1e-12, t2);
  state.counters["steps_per_s_1thread"] = steps * 8 / std::max(1e-12, t1);
  state.counters["steps_per_s_2threads"] = steps * 8 / std::max(1e-12, t2);
}

#ifdef G1SIM_HAS_MUJOCO
// The same G1 task on MuJoCo, one env, one thread: arg0 = terrain.
void BM_sim_mujoco_lying(benchmark::State& state) {
  g1sim::SimConfig c = sim_bench_config(1, 1);
  c.physics = g1sim::Physics::kMujoco;
  sim_bench_run(state, static_cast<Terrain>(state.range(0)), true, 1, 1, &c);
  state.SetLabel(unirelo::terrain_name(static_cast<Terrain>(state.range(0))));
}
void BM_sim_mujoco_standing(benchmark::State& state) {
  g1sim::SimConfig c = sim_bench_config(1, 1);
  c.physics = g1sim::Physics::kMujoco;
  sim_bench_run(state, static_cast<Terrain>(state.range(0)), false, 1, 1, &c);
  state.SetLabel(unirelo::terrain_name(static_cast<Terrain>(state.range(0))));
}

// Bullet vs MuJoCo on flat, one env each, stepped in alternation (25 control steps per turn) so the
// machine's drift cancels; arg0 = 1 lying (template hold), 0 standing (balance controller). Counter
// `mujoco_over_bullet` = MuJoCo's time per control step / Bullet's.
void BM_sim_engine_ratio(benchmark::State& state) {
  const bool lying = state.range(0) != 0;
  g1sim::SimConfig cm = sim_bench_config(1, 1);
  cm.physics = g1sim::Physics::kMujoco;
  g1sim::VecEnv bt(sim_bench_config(1, 1)), mj(cm);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints));
  auto advance = [&](g1sim::VecEnv& env, int n) {
    for (int k = 0; k < n; ++k) {
      lying ? sim_bench_hold(env, a) : sim_bench_balance(env, Terrain::kFlat, a);
      env.step(a.data());
    }
  };
  for (g1sim::VecEnv* env : {&bt, &mj}) {
    sim_bench_reset(*env, Terrain::kFlat, lying);
    advance(*env, 25);
  }
  using clock = std::chrono::steady_clock;
  double tb = 0, tm = 0;
  long steps = 0;
  for (auto _ : state) {
    for (g1sim::VecEnv* env : {&bt, &mj}) {
      const auto t0 = clock::now();
      advance(*env, 25);
      (env == &bt ? tb : tm) += std::chrono::duration<double>(clock::now() - t0).count();
    }
    steps += 25;
    if (!lying && steps % 250 == 0) {
      state.PauseTiming();
      sim_bench_reset(bt, Terrain::kFlat, false);
      sim_bench_reset(mj, Terrain::kFlat, false);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(2 * steps);
  state.counters["mujoco_over_bullet"] = tm / std::max(1e-12, tb);
  state.counters["steps_per_s_bullet"] = steps / std::max(1e-12, tb);
  state.counters["steps_per_s_mujoco"] = steps / std::max(1e-12, tm);
  state.SetLabel(lying ? "lying" : "standing");
}
BENCHMARK(BM_sim_mujoco_lying)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_mujoco_standing)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_engine_ratio)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(6.0)->UseRealTime();
#endif

BENCHMARK(BM_sim_lying_contacts)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_gravel_contacts)->Args({0, 1})->Args({1, 1})->Args({0, 0})->Args({1, 0})->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_gravel_ratio)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(6.0)->UseRealTime();
BENCHMARK(BM_sim_idle_ratio)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(6.0)->UseRealTime();
BENCHMARK(BM_sim_lying_scaling)->Unit(benchmark::kMillisecond)->MinTime(6.0)->UseRealTime();
BENCHMARK(BM_sim_lying_solver)->Args({10, 0})->Args({5, 1})->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_lying)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_standing)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_sim_lying_threads)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->MinTime(3.0)->UseRealTime();

}  // namespace
