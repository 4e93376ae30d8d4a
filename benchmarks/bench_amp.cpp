// Benchmarks for unirelo/amp.hpp: branch reward, gated style fusion, discriminator objective and
// the AmpHistory ring buffer (push + window, batched gather).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "unirelo/amp.hpp"

namespace {

template <typename S>
std::vector<S> amp_bench_uniform(std::size_t n, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<S> v(n);
  for (auto& x : v) x = static_cast<S>(u(rng));
  return v;
}

template <typename S>
void BM_amp_branch_reward(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::vector<S> phi = amp_bench_uniform<S>(n, -2.0, 4.0, 2u);
  std::vector<S> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) out[k] = unirelo::branch_reward(phi[k]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

template <typename S>
void BM_amp_style_fusion(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::vector<S> alpha = amp_bench_uniform<S>(n, 0.0, 1.0, 3u);
  const std::vector<S> phi = amp_bench_uniform<S>(3 * n, -2.0, 4.0, 4u);
  std::vector<S> out(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) {
      const unirelo::Vec3<S> p(phi[3 * k], phi[3 * k + 1], phi[3 * k + 2]);
      out[k] = unirelo::style_reward(unirelo::gates(alpha[k]), p);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

template <typename S>
void BM_amp_lsq_loss(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto un = static_cast<std::size_t>(n);
  const std::vector<S> ref = amp_bench_uniform<S>(un, -2.0, 2.0, 5u);
  const std::vector<S> pol = amp_bench_uniform<S>(un, -2.0, 2.0, 6u);
  const std::vector<S> w = amp_bench_uniform<S>(un, 0.0, 1.0, 7u);
  std::vector<S> g_ref(un), g_pi(un);
  for (auto _ : state) {
    const auto loss = unirelo::lsq_discriminator_loss(ref.data(), n, pol.data(), w.data(), n, g_ref.data(), g_pi.data());
    benchmark::DoNotOptimize(loss.total);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0) * 2);
}

// One control step of every env: push one frame (D = 60) and read the 1/5/10 windows.
template <typename S>
void BM_amp_history_push_window(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int dim = 60;
  unirelo::AmpHistory<S> hist(n, dim);
  const std::vector<S> frames = amp_bench_uniform<S>(static_cast<std::size_t>(n * dim), -1.0, 1.0, 8u);
  S acc = S(0);
  for (auto _ : state) {
    hist.push_all(frames.data());
    for (int e = 0; e < n; ++e) {
      for (const int h : unirelo::kBranchHorizon) acc += hist.window(e, h)(0, 0);
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

// Batched export of the H = 10 windows to a contiguous [N, D·H] block.
template <typename S>
void BM_amp_history_gather10(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int dim = 60;
  unirelo::AmpHistory<S> hist(n, dim);
  std::vector<S> out(static_cast<std::size_t>(n * dim * 10));
  for (auto _ : state) {
    hist.gather(10, out.data(), dim * 10, n);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_amp_branch_reward, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_amp_branch_reward, double)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_amp_style_fusion, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_amp_style_fusion, double)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_amp_lsq_loss, float)->Arg(4096);
BENCHMARK_TEMPLATE(BM_amp_lsq_loss, double)->Arg(4096);
BENCHMARK_TEMPLATE(BM_amp_history_push_window, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_amp_history_push_window, double)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_amp_history_gather10, float)->Arg(4096);
BENCHMARK_TEMPLATE(BM_amp_history_gather10, double)->Arg(4096);
