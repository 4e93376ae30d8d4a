// Benchmarks for unirelo/energy.hpp: error vector + energy + progress α per env, potential tracker.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "unirelo/energy.hpp"

namespace {

template <typename S>
struct EnergyBenchInput {
  std::vector<S> margin, knee, slip, h, o, down;
  explicit EnergyBenchInput(std::size_t n) : margin(n), knee(n), slip(n), h(n), o(n), down(n) {
    std::mt19937 rng(9u);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      margin[k] = static_cast<S>(0.2 * u(rng) - 0.15);
      knee[k] = static_cast<S>(0.3 * u(rng));
      slip[k] = static_cast<S>(0.1 * u(rng));
      h[k] = static_cast<S>(0.1 + 0.7 * u(rng));
      o[k] = static_cast<S>(2 * u(rng) - 1);
      down[k] = static_cast<S>(0.3 * u(rng));
    }
  }
};

template <typename S>
void BM_energy_progress(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const EnergyBenchInput<S> in(n);
  const unirelo::EnergyParams<S> p;
  std::vector<S> alpha(n);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k) {
      const unirelo::Terrain xi = static_cast<unirelo::Terrain>(k & 3u);
      unirelo::RecoveryErrorInputs<S> ei;
      ei.margin = in.margin[k];
      ei.knee_err = in.knee[k];
      ei.slip = in.slip[k];
      ei.h = in.h[k];
      ei.o = in.o[k];
      ei.down = in.down[k];
      const auto e = unirelo::recovery_errors(ei, xi, p);
      alpha[k] = unirelo::progress(unirelo::recovery_energy(e, p), p);
    }
    benchmark::DoNotOptimize(alpha.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

template <typename S>
void BM_energy_potential_tracker(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  unirelo::PotentialTracker<S> tracker(n);
  const unirelo::TcgParams<S> tp;
  std::vector<S> energy(static_cast<std::size_t>(n));
  std::mt19937 rng(10u);
  std::uniform_real_distribution<double> u(0.0, 8.0);
  for (auto& e : energy) e = static_cast<S>(u(rng));
  for (int e = 0; e < n; ++e) tracker.reset(e, energy[static_cast<std::size_t>(e)]);
  S acc = S(0);
  for (auto _ : state) {
    for (int e = 0; e < n; ++e) acc += tracker.step(e, energy[static_cast<std::size_t>(e)], tp);
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_energy_progress, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_energy_progress, double)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_energy_potential_tracker, float)->Arg(4096);
BENCHMARK_TEMPLATE(BM_energy_potential_tracker, double)->Arg(4096);
