// Benchmarks for unirelo/pipeline.hpp: the whole per-env reward pipeline (stage 1 + style stage),
// single env and batched over 1..4096 envs (items/s = envs/s).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "unirelo/pipeline.hpp"

namespace {

constexpr int kPipelineBenchJoints = 29;

// Random but plausible per-env signals with their joint buffers (which the StepSignals point into).
template <typename S>
struct PipelineBenchEnvs {
  std::vector<unirelo::StepSignals<S>> signals;
  std::vector<S> joints;
  std::vector<S> phi;
  std::vector<S> q_lower, q_upper;  // shared by all envs, as a simulator would

  explicit PipelineBenchEnvs(int n) : signals(static_cast<std::size_t>(n)), joints(static_cast<std::size_t>(n) * 5 * kPipelineBenchJoints), phi(3 * static_cast<std::size_t>(n)),
        q_lower(kPipelineBenchJoints, S(-1.5)), q_upper(kPipelineBenchJoints, S(1.5)) {
    std::mt19937 rng(7u);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (auto& v : joints) v = static_cast<S>(u(rng));
    for (auto& v : phi) v = static_cast<S>(u(rng) + 0.5);
    const double cx[4] = {-0.05, -0.05, 0.12, 0.12};
    const double cy[4] = {0.025, -0.025, 0.03, -0.03};
    for (int e = 0; e < n; ++e) {
      auto& s = signals[static_cast<std::size_t>(e)];
      s.terrain = static_cast<unirelo::Terrain>(e & 3);
      s.n_W = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 1.0).normalized().cast<S>();
      s.h = static_cast<S>(0.45 + 0.4 * u(rng));
      s.o = static_cast<S>(u(rng));
      s.p_WC = Eigen::Vector3d(0.05 + 0.08 * u(rng), 0.08 * u(rng), 0.6).cast<S>();
      s.v_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      s.w_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      s.command = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      s.num_corners = 8;
      for (int foot = 0; foot < 2; ++foot)
        for (int k = 0; k < 4; ++k) {
          const auto i = static_cast<std::size_t>(4 * foot + k);
          s.p_WFc[i] = Eigen::Vector3d(cx[k], (foot ? -0.1 : 0.1) + cy[k], 0.01 * u(rng)).cast<S>();
          s.corner_active[i] = u(rng) > -0.6;
        }
      s.num_sites = 8;
      for (auto& p : s.p_WS) p = Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.0).cast<S>();
      for (auto& f : s.f_WS) f = Eigen::Vector3d(5 * u(rng), 5 * u(rng), 60 * u(rng) + 30).cast<S>();
      for (auto& v : s.v_WF) v = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.0).cast<S>();
      s.knee = {static_cast<S>(0.5 + 0.4 * u(rng)), static_cast<S>(0.5 + 0.4 * u(rng))};
      s.num_joints = kPipelineBenchJoints;
      S* base = joints.data() + static_cast<std::size_t>(e) * 5 * kPipelineBenchJoints;
      s.q = base;
      s.qd = base + kPipelineBenchJoints;
      s.tau = base + 2 * kPipelineBenchJoints;
      s.action = base + 3 * kPipelineBenchJoints;
      s.prev_action = base + 4 * kPipelineBenchJoints;
      s.q_lower = q_lower.data();
      s.q_upper = q_upper.data();
    }
  }
};

// One env per iteration (cycling through 256 different states): evaluate + apply_style.
template <typename S>
void BM_pipeline_env(benchmark::State& state) {
  const PipelineBenchEnvs<S> envs(256);
  const unirelo::PipelineParams<S> p;
  unirelo::PotentialTracker<S> tracker(256);
  unirelo::RewardBreakdown<S> b;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t e = k++ & 255u;
    unirelo::evaluate(envs.signals[e], tracker, static_cast<int>(e), p, b);
    unirelo::apply_style(unirelo::Vec3<S>(envs.phi[3 * e], envs.phi[3 * e + 1], envs.phi[3 * e + 2]), p, b);
    benchmark::DoNotOptimize(b);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

// One env per iteration, cycling through a pool of range(0) states: with 4096 states the working
// set (≈2.5 KB per env) leaves the cache, which separates memory cost from the batched API's cost.
template <typename S>
void BM_pipeline_env_pool(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const PipelineBenchEnvs<S> envs(n);
  const unirelo::PipelineParams<S> p;
  unirelo::PotentialTracker<S> tracker(n);
  unirelo::RewardBreakdown<S> b;
  int e = 0;
  for (auto _ : state) {
    const auto k = static_cast<std::size_t>(e);
    unirelo::evaluate(envs.signals[k], tracker, e, p, b);
    unirelo::apply_style(unirelo::Vec3<S>(envs.phi[3 * k], envs.phi[3 * k + 1], envs.phi[3 * k + 2]), p, b);
    benchmark::DoNotOptimize(b);
    if (++e == n) e = 0;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

// N envs per iteration through the batched API (K × N output, one column per env).
template <typename S>
void BM_pipeline_batch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const PipelineBenchEnvs<S> envs(n);
  const unirelo::PipelineParams<S> p;
  unirelo::PotentialTracker<S> tracker(n);
  std::vector<S> out(static_cast<std::size_t>(unirelo::kRewardRows) * static_cast<std::size_t>(n));
  unirelo::RewardMatrixMap<S> om(out.data(), unirelo::kRewardRows, n);
  const unirelo::PhiMatrixMap<S> pm(envs.phi.data(), 3, n);
  for (auto _ : state) {
    unirelo::evaluate_batch(envs.signals.data(), 0, n, tracker, p, om);
    unirelo::apply_style_batch(pm, 0, n, p, om);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * n);
}

BENCHMARK_TEMPLATE(BM_pipeline_env, float);
BENCHMARK_TEMPLATE(BM_pipeline_env, double);
BENCHMARK_TEMPLATE(BM_pipeline_env_pool, double)->Arg(256)->Arg(4096);
BENCHMARK_TEMPLATE(BM_pipeline_batch, float)->RangeMultiplier(4)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_pipeline_batch, double)->RangeMultiplier(4)->Range(1, 4096);

}  // namespace
