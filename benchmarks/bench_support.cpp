// Benchmarks for unirelo/support.hpp: tangent frame and signed support margin (Eq. 6) for 8 foot
// corners, for 8 corners + 6 non-foot sites, and for 16..256 reported contacts (the hull walk).
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <random>
#include <vector>

#include "unirelo/support.hpp"

namespace {

template <typename S>
struct SupportBenchCase {
  unirelo::TangentFrame<S> frame;
  std::array<unirelo::Vec3<S>, 8> corners;
  std::array<bool, 8> active;
  std::array<unirelo::Vec3<S>, 16> sites;
  std::array<bool, 16> site_active;
  unirelo::Vec3<S> p_WC;
};

// A pool of realistic configurations (two G1 soles, a few corners lifted, CoM near the feet, a
// slightly tilted normal), so the branch predictor cannot memorize one case.
template <typename S>
std::vector<SupportBenchCase<S>> support_bench_pool(std::size_t n) {
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double cx[4] = {-0.05, -0.05, 0.12, 0.12};
  const double cy[4] = {0.025, -0.025, 0.03, -0.03};
  std::vector<SupportBenchCase<S>> pool(n);
  for (auto& c : pool) {
    c.frame = unirelo::make_tangent_frame<S>(unirelo::Vec3<S>(S(0.2 * u(rng)), S(0.2 * u(rng)), S(1)));
    for (int foot = 0; foot < 2; ++foot)
      for (int k = 0; k < 4; ++k) {
        const auto i = static_cast<std::size_t>(4 * foot + k);
        c.corners[i] = Eigen::Vector3d(cx[k] + 0.1 * foot * u(rng), (foot ? -0.1 : 0.1) + cy[k], 0.01 * u(rng)).cast<S>();
        c.active[i] = u(rng) > -0.6;
      }
    for (std::size_t j = 0; j < 16; ++j) {
      c.sites[j] = Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.0).cast<S>();
      c.site_active[j] = j >= 2 && j < 8;  // 6 non-foot sites
    }
    c.p_WC = Eigen::Vector3d(0.05 + 0.08 * u(rng), 0.08 * u(rng), 0.6).cast<S>();
  }
  return pool;
}

template <typename S>
void BM_support_margin_corners(benchmark::State& state) {
  const auto pool = support_bench_pool<S>(256);
  const unirelo::SupportParams<S> p;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& c = pool[k++ & 255u];
    auto r = unirelo::support_margin(c.frame, c.corners.data(), c.active.data(), 8, c.p_WC, p);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

template <typename S>
void BM_support_margin_corners_sites(benchmark::State& state) {
  const auto pool = support_bench_pool<S>(256);
  const unirelo::SupportParams<S> p;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& c = pool[k++ & 255u];
    auto r = unirelo::support_margin(c.frame, c.corners.data(), c.active.data(), 8, c.p_WC, p, c.sites.data(),
                                     c.site_active.data(), 16);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

// A simulator reporting every contact of both soles: range(0) points (above kMaxSupportPoints the
// kernel takes its buffer-free hull walk), scattered over two soles, so the hull stays small.
template <typename S>
void BM_support_margin_many_contacts(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937 rng(6u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr std::size_t kCases = 64;
  std::vector<std::vector<unirelo::Vec3<S>>> pts(kCases, std::vector<unirelo::Vec3<S>>(n));
  std::vector<unirelo::Vec3<S>> com(kCases);
  for (std::size_t c = 0; c < kCases; ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      const double foot = i % 2 == 0 ? 0.1 : -0.1;
      pts[c][i] = Eigen::Vector3d(0.08 * u(rng) + 0.03, foot + 0.03 * u(rng), 0.005 * u(rng)).cast<S>();
    }
    com[c] = Eigen::Vector3d(0.05 + 0.08 * u(rng), 0.08 * u(rng), 0.6).cast<S>();
  }
  const std::unique_ptr<bool[]> active(new bool[n]);
  for (std::size_t i = 0; i < n; ++i) active[i] = true;
  const auto frame = unirelo::make_tangent_frame<S>(unirelo::Vec3<S>::UnitZ());
  const unirelo::SupportParams<S> p;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t c = k++ % kCases;
    auto r = unirelo::support_margin(frame, pts[c].data(), active.get(), static_cast<int>(n), com[c], p);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

template <typename S>
void BM_support_tangent_frame(benchmark::State& state) {
  const auto pool = support_bench_pool<S>(256);
  std::size_t k = 0;
  for (auto _ : state) {
    auto f = unirelo::make_tangent_frame<S>(pool[k++ & 255u].p_WC);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

BENCHMARK_TEMPLATE(BM_support_margin_corners, float);
BENCHMARK_TEMPLATE(BM_support_margin_corners, double);
BENCHMARK_TEMPLATE(BM_support_margin_corners_sites, float);
BENCHMARK_TEMPLATE(BM_support_margin_corners_sites, double);
BENCHMARK_TEMPLATE(BM_support_margin_many_contacts, float)->RangeMultiplier(2)->Range(16, 256);
BENCHMARK_TEMPLATE(BM_support_margin_many_contacts, double)->RangeMultiplier(2)->Range(16, 256);
BENCHMARK_TEMPLATE(BM_support_tangent_frame, float);
BENCHMARK_TEMPLATE(BM_support_tangent_frame, double);

}  // namespace
