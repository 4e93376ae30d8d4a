// Benchmarks for unirelo/terms.hpp: the five regularization terms for the 29-joint G1, per env.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "unirelo/terms.hpp"

namespace {

template <typename S>
void BM_terms_regularization29(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int nj = 29;
  const auto len = static_cast<std::size_t>(n * nj);
  std::mt19937 rng(13u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<S> a(len), ap(len), qd(len), tau(len), q(len), lo(len, S(-0.9)), up(len, S(0.9));
  for (std::size_t i = 0; i < len; ++i) {
    a[i] = static_cast<S>(u(rng));
    ap[i] = static_cast<S>(u(rng));
    qd[i] = static_cast<S>(10 * u(rng));
    tau[i] = static_cast<S>(50 * u(rng));
    q[i] = static_cast<S>(u(rng));
  }
  std::vector<unirelo::StepSignals<S>> sig(static_cast<std::size_t>(n));
  for (int e = 0; e < n; ++e) {
    auto& s = sig[static_cast<std::size_t>(e)];
    const std::size_t off = static_cast<std::size_t>(e * nj);
    s.num_joints = nj;
    s.action = a.data() + off;
    s.prev_action = ap.data() + off;
    s.qd = qd.data() + off;
    s.tau = tau.data() + off;
    s.q = q.data() + off;
    s.q_lower = lo.data() + off;
    s.q_upper = up.data() + off;
    s.num_undesired_contacts = e % 2;
  }
  const unirelo::RegParams<S> p;
  std::vector<S> out(static_cast<std::size_t>(n));
  for (auto _ : state) {
    for (int e = 0; e < n; ++e) out[static_cast<std::size_t>(e)] = unirelo::regularization(sig[static_cast<std::size_t>(e)], p).total;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_terms_regularization29, float)->RangeMultiplier(8)->Range(1, 4096);
BENCHMARK_TEMPLATE(BM_terms_regularization29, double)->RangeMultiplier(8)->Range(1, 4096);
