// Benchmarks for unirelo/gates.hpp: gates, derivative and gate_weights over a batch of envs.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "unirelo/gates.hpp"

namespace {

template <typename S>
std::vector<S> gates_bench_alphas(std::size_t n) {
  std::mt19937 rng(1u);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  std::vector<S> a(n);
  for (auto& v : a) v = static_cast<S>(u(rng));
  return a;
}

template <typename S>
void BM_gates_continuous(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::vector<S> a = gates_bench_alphas<S>(n);
  std::vector<unirelo::Vec3<S>> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) out[k] = unirelo::gates(a[k]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

template <typename S>
void BM_gates_derivative(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::vector<S> a = gates_bench_alphas<S>(n);
  std::vector<unirelo::Vec3<S>> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) out[k] = unirelo::gates_derivative(a[k]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

template <typename S>
void BM_gates_hard(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::vector<S> a = gates_bench_alphas<S>(n);
  std::vector<unirelo::Vec3<S>> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) out[k] = unirelo::gate_weights(a[k], unirelo::GateMode::kHard);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_gates_continuous, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_gates_continuous, double)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_gates_derivative, float)->Arg(4096);
BENCHMARK_TEMPLATE(BM_gates_derivative, double)->Arg(4096);
BENCHMARK_TEMPLATE(BM_gates_hard, float)->Arg(4096);
BENCHMARK_TEMPLATE(BM_gates_hard, double)->Arg(4096);
