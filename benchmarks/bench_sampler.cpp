// Benchmarks for unirelo/sampler.hpp: TPP draw (sum-tree descent) and update (K leaves + I_j) at
// J templates × 4 terrains; target for a draw at 100 × 4 is ≤ 200 ns.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "unirelo/sampler.hpp"

namespace {

template <typename Scalar>
unirelo::TppSampler<Scalar> sampler_bench_make(int templates) {
  unirelo::TppSampler<Scalar> s(templates, unirelo::kNumTerrains, {}, 17);
  unirelo::Xoshiro256ss rng(3);
  for (int e = 0; e < 20 * templates; ++e) {
    const auto c = s.sample();
    s.update(c, rng.uniform01<double>() < 0.5, static_cast<Scalar>(100.0 * rng.uniform01<double>()));
  }
  return s;
}

template <typename Scalar>
void sampler_draw(benchmark::State& state) {
  auto s = sampler_bench_make<Scalar>(static_cast<int>(state.range(0)));
  std::int64_t acc = 0;
  for (auto _ : state) {
    const auto c = s.sample();
    acc += c.template_index + c.terrain_index;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations());
}

template <typename Scalar>
void sampler_update(benchmark::State& state) {
  auto s = sampler_bench_make<Scalar>(static_cast<int>(state.range(0)));
  unirelo::Xoshiro256ss rng(9);
  // Returns inside the already observed range, so this measures the O(K log n) path, not a rebuild.
  const Scalar lo = s.return_range_min(), hi = s.return_range_max();
  std::uint64_t i = 0;
  for (auto _ : state) {
    const unirelo::TppCell c{static_cast<int>(i % static_cast<std::uint64_t>(s.num_templates())),
                             static_cast<int>((i / 7) % 4)};
    s.update(c, (i & 1u) != 0, lo + (hi - lo) * rng.uniform01<Scalar>());
    ++i;
  }
  benchmark::DoNotOptimize(s.total_weight());
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK_TEMPLATE(sampler_draw, float)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK_TEMPLATE(sampler_draw, double)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK_TEMPLATE(sampler_update, float)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK_TEMPLATE(sampler_update, double)->Arg(100)->Arg(1000)->Arg(10000);
