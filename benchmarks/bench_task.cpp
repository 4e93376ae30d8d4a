// Benchmarks for unirelo/task.hpp: heading frame + command tracking + rise + blend per env.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "unirelo/task.hpp"

namespace {

template <typename S>
struct TaskBenchEnv {
  unirelo::Vec3<S> v_WR, w_WR, n_W, cmd;
  unirelo::Mat3<S> R_WB;
  S h, o, alpha;
};

template <typename S>
std::vector<TaskBenchEnv<S>> task_bench_envs(std::size_t n) {
  std::mt19937 rng(12u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<TaskBenchEnv<S>> envs(n);
  for (auto& e : envs) {
    e.v_WR = unirelo::Vec3<S>(static_cast<S>(u(rng)), static_cast<S>(u(rng)), static_cast<S>(0.1 * u(rng)));
    e.w_WR = unirelo::Vec3<S>(static_cast<S>(u(rng)), static_cast<S>(u(rng)), static_cast<S>(u(rng)));
    e.n_W = unirelo::Vec3<S>(static_cast<S>(0.2 * u(rng)), static_cast<S>(0.2 * u(rng)), S(1)).normalized();
    e.cmd = unirelo::Vec3<S>(static_cast<S>(u(rng)), static_cast<S>(0.5 * u(rng)), static_cast<S>(u(rng)));
    const S c = static_cast<S>(std::cos(3 * u(rng))), s = static_cast<S>(std::sin(3 * u(rng)));
    e.R_WB << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
    e.h = static_cast<S>(0.45 + 0.35 * u(rng));
    e.o = static_cast<S>(u(rng));
    e.alpha = static_cast<S>(0.5 + 0.5 * u(rng));
  }
  return envs;
}

template <typename S>
void BM_task_reward(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto envs = task_bench_envs<S>(n);
  const unirelo::TaskParams<S> p;
  std::vector<S> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) {
      const auto& e = envs[k];
      const S rise = unirelo::rise_reward(e.h, e.o, p);
      const S cmd = unirelo::command_reward(e.v_WR, e.w_WR, e.n_W, e.R_WB, e.cmd, p);
      out[k] = unirelo::task_reward(e.alpha, rise, cmd);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

template <typename S>
void BM_task_heading_frame(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto envs = task_bench_envs<S>(n);
  std::vector<unirelo::Vec3<S>> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) {
      const auto& e = envs[k];
      out[k] = unirelo::heading_velocities(unirelo::heading_frame(e.n_W, e.R_WB), e.v_WR, e.w_WR);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_task_reward, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_task_reward, double)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_task_heading_frame, float)->Arg(4096);
BENCHMARK_TEMPLATE(BM_task_heading_frame, double)->Arg(4096);
