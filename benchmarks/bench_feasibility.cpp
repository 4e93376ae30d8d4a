// Benchmarks for unirelo/feasibility.hpp: the whole feasibility assessment (n_c, ζ, knee, slip,
// downhill drift, R_feas of Eq. 7-8) per env.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "unirelo/feasibility.hpp"

namespace {

template <typename S>
std::vector<unirelo::StepSignals<S>> feasibility_bench_pool(std::size_t n) {
  std::mt19937 rng(6u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<unirelo::StepSignals<S>> pool(n);
  for (std::size_t e = 0; e < n; ++e) {
    auto& s = pool[e];
    s.terrain = static_cast<unirelo::Terrain>(e & 3u);
    s.n_W = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 1.0).cast<S>();
    s.h = static_cast<S>(0.45 + 0.4 * u(rng));
    s.o = static_cast<S>(u(rng));
    s.v_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
    s.num_sites = 8;
    for (auto& f : s.f_WS) f = Eigen::Vector3d(5 * u(rng), 5 * u(rng), 60 * u(rng) + 30).cast<S>();
    for (auto& v : s.v_WF) v = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.0).cast<S>();
    s.knee = {static_cast<S>(0.5 + 0.4 * u(rng)), static_cast<S>(0.5 + 0.4 * u(rng))};
  }
  return pool;
}

template <typename S>
void BM_feasibility_env(benchmark::State& state) {
  const auto pool = feasibility_bench_pool<S>(256);
  std::vector<unirelo::TangentFrame<S>> frames;
  for (const auto& s : pool) frames.push_back(unirelo::make_tangent_frame<S>(s.n_W));
  const unirelo::FeasibilityParams<S> p;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ & 255u;
    auto r = unirelo::feasibility(pool[i], frames[i], S(0.03), p);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

BENCHMARK_TEMPLATE(BM_feasibility_env, float);
BENCHMARK_TEMPLATE(BM_feasibility_env, double);

}  // namespace
