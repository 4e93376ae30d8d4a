// bench_trainer.cpp — trainer throughput and memory (see docs/trainer.md for the recorded figures).
//   trainer_Throughput/<envs>: pure env stepping (zero actions, same episode resets) vs end-to-end
//     training on the same env; counters env_sps, train_sps, ratio (target ≥ 0.70) and the time
//     split of an iteration (frac_sim, frac_inference, frac_ppo, frac_disc).
//   trainer_PeakMemory256: one training iteration at 256 envs; counter vmhwm_gib (target ≤ 4).
// Backend: env.backend = bullet when built with the sim, else the fake env (the ratio is then meaningless).
#include <benchmark/benchmark.h>

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "trainer/app.hpp"
#include "trainer/config.hpp"

namespace {

using trainer::TrainConfig;

TrainConfig trainer_bench_config(int envs) {
  TrainConfig c = trainer::load_config(std::string(UNIRELO_SOURCE_DIR) + "/examples/configs/main_job.yaml");
#ifndef UNIRELO_TRAINER_HAS_G1
  c.env.backend = "fake";
#endif
  c.env.num_envs = envs;
  c.run.progress = false;
  c.run.eval_episodes = 0;
  return c;
}

double trainer_bench_vmhwm_gib() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / (1024.0 * 1024.0);  // kB → GiB
  return -1;
}

void trainer_Throughput(benchmark::State& state) {
  const int envs = static_cast<int>(state.range(0));
  const auto cfg = trainer_bench_config(envs);
  auto tr = trainer::make_trainer(cfg);
  auto& env = tr->env();
  const int A = env.action_dim();
  std::vector<float> zeros(static_cast<std::size_t>(A) * envs, 0.f);
  (void)tr->run_iteration();  // warm-up (allocations, first discriminator step)
  double env_sps = 0, train_sps = 0;
  trainer::Trainer::Timing split;
  for (auto _ : state) {
    const int steps = cfg.run.steps_per_env;
    const auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < steps; ++t) env.step(zeros.data());
    const double t_env = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    env_sps = steps * envs / t_env;
    const auto t1 = std::chrono::steady_clock::now();
    (void)tr->run_iteration();
    const double t_train = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    train_sps = steps * envs / t_train;
    split = tr->last_timing();
    state.SetIterationTime(t_train);
  }
  state.counters["env_sps"] = env_sps;
  state.counters["train_sps"] = train_sps;
  state.counters["ratio"] = train_sps / env_sps;
  state.counters["frac_sim"] = split.sim / split.total;
  state.counters["frac_inference"] = split.inference / split.total;
  state.counters["frac_ppo"] = split.ppo / split.total;
  state.counters["frac_disc"] = split.disc / split.total;
  state.counters["iter_s"] = split.total;
  state.SetItemsProcessed(state.iterations() * cfg.run.steps_per_env * envs);
}
BENCHMARK(trainer_Throughput)->Arg(32)->Arg(128)->Iterations(3)->UseManualTime()->Unit(benchmark::kSecond);

void trainer_PeakMemory256(benchmark::State& state) {
  auto cfg = trainer_bench_config(256);
  cfg.run.steps_per_env = 24;
  for (auto _ : state) {
    auto tr = trainer::make_trainer(cfg);
    (void)tr->run_iteration();
    state.counters["iter_s"] = tr->last_timing().total;
  }
  state.counters["vmhwm_gib"] = trainer_bench_vmhwm_gib();
}
BENCHMARK(trainer_PeakMemory256)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
