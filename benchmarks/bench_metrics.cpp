// Benchmarks for unirelo/metrics.hpp: TrialTracker::step over a batch of environments (1..4096),
// one tracker per environment, all past the stand so the full post-stand path (ASM + CTE) runs.
#include <benchmark/benchmark.h>

#include <vector>

#include "unirelo/metrics.hpp"

namespace {

template <typename Scalar>
void metrics_tracker_step(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  unirelo::TrackingParams<Scalar> tp;
  tp.eval_duration = Scalar(1e6);  // keep every step inside the command window
  tp.settle_delay = Scalar(0);
  std::vector<unirelo::TrialTracker<Scalar>> trackers(n, unirelo::TrialTracker<Scalar>(Scalar(0.02), {}, tp));
  std::vector<unirelo::TrialSample<Scalar>> samples(n);
  for (std::size_t i = 0; i < n; ++i) {
    samples[i].h = Scalar(0.72);
    samples[i].o = Scalar(0.97);
    samples[i].margin = Scalar(0.03) + Scalar(1e-4) * static_cast<Scalar>(i % 7);
    samples[i].v_x = Scalar(0.24);
    samples[i].v_y = Scalar(0.01);
    samples[i].w_z = Scalar(-0.02);
    samples[i].command = unirelo::Vec3<Scalar>(Scalar(0.25), Scalar(0), Scalar(0));
    for (int k = 0; k < 30; ++k) trackers[i].step(samples[i]);  // past the 25-step hold
  }
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) trackers[i].step(samples[i]);
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(trackers[0].result().cte);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}

}  // namespace

BENCHMARK_TEMPLATE(metrics_tracker_step, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(metrics_tracker_step, double)->RangeMultiplier(8)->Range(1, 4096);
