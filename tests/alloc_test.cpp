// Allocation test: the hot paths (support margin, feasibility, per-env and batched pipeline, style
// stage) perform no heap allocation after warm-up. Global operator new/delete are replaced in this
// test executable by counting versions (tests/common/counting_new.hpp); a CountingWindow measures the calls under test.
#include "unirelo/pipeline.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "common/counting_new.hpp"

namespace {

using unirelo::StepSignals;
using unirelo::Vec3;

using unirelo_test::CountingWindow;

template <typename Scalar>
class AllocTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(AllocTest, Scalars);

constexpr int kJ = 29;

template <typename Scalar>
StepSignals<Scalar> make_state(std::mt19937& rng, std::vector<Scalar>& joints, int e) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  StepSignals<Scalar> s;
  for (auto& v : s.p_WFc) v = Eigen::Vector3d(0.15 * u(rng), 0.15 * u(rng), 0.0).cast<Scalar>();
  for (auto& v : s.p_WS) v = Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), 0.0).cast<Scalar>();
  for (auto& v : s.f_WS) v = Eigen::Vector3d(5 * u(rng), 5 * u(rng), 60 * u(rng) + 30).cast<Scalar>();
  for (auto& v : s.v_WF) v = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.0).cast<Scalar>();
  for (auto& a : s.corner_active) a = u(rng) > -0.3;
  s.terrain = static_cast<unirelo::Terrain>(e % 4);
  s.n_W = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 1.0).cast<Scalar>();
  s.h = static_cast<Scalar>(0.45 + 0.4 * u(rng));
  s.o = static_cast<Scalar>(u(rng));
  s.p_WC = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.6).cast<Scalar>();
  s.v_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<Scalar>();
  s.w_WR = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<Scalar>();
  s.command = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<Scalar>();
  s.num_corners = 8;
  s.num_sites = 16;
  s.knee = {static_cast<Scalar>(0.4 + 0.3 * u(rng)), static_cast<Scalar>(0.4 + 0.3 * u(rng))};
  s.num_joints = kJ;
  Scalar* base = joints.data() + static_cast<std::size_t>(e) * 7 * kJ;
  s.q = base;
  s.qd = base + kJ;
  s.tau = base + 2 * kJ;
  s.action = base + 3 * kJ;
  s.prev_action = base + 4 * kJ;
  s.q_lower = base + 5 * kJ;
  s.q_upper = base + 6 * kJ;
  return s;
}

TEST(AllocCounter, DetectsAllocations) {
  // Positive control: the counter sees an ordinary allocation, so the zero checks below can fail.
  CountingWindow w;
  std::vector<int>* v = new std::vector<int>(100, 1);
  const long seen = w.count();
  delete v;
  EXPECT_GE(seen, 2);
}

TYPED_TEST(AllocTest, HotPathsDoNotAllocate) {
  using S = TypeParam;
  constexpr int kRows = unirelo::kRewardRows;
  const int n = 64;
  std::mt19937 rng(17);
  std::vector<S> joints(static_cast<std::size_t>(n) * 7 * kJ);
  for (auto& v : joints) v = static_cast<S>(std::uniform_real_distribution<double>(-1.0, 1.0)(rng));
  std::vector<StepSignals<S>> signals;
  for (int e = 0; e < n; ++e) signals.push_back(make_state<S>(rng, joints, e));
  std::vector<S> out(static_cast<std::size_t>(kRows) * n), phi(3 * static_cast<std::size_t>(n), S(0.3));
  unirelo::PipelineParams<S> p;
  unirelo::PipelineParams<S> p_sites = p;
  p_sites.support.include_nonfoot_sites = true;
  unirelo::PotentialTracker<S> tracker(n);
  unirelo::RewardMatrixMap<S> om(out.data(), kRows, n);
  const unirelo::PhiMatrixMap<S> pm(phi.data(), 3, n);

  // Degenerate support sets on the flat frame with exactly representable coordinates: exact
  // duplicates and exactly collinear points force CGAL's predicates onto their exact fallback.
  const unirelo::TangentFrame<S> flat = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  std::array<Vec3<S>, 8> collinear, dup, mixed;
  std::array<bool, 8> all;
  all.fill(true);
  for (int i = 0; i < 8; ++i) {
    collinear[static_cast<std::size_t>(i)] = Vec3<S>(S(i) / 8, S(i) / 4, 0);
    dup[static_cast<std::size_t>(i)] = Vec3<S>(S(0.25), S(0.5), 0);
    mixed[static_cast<std::size_t>(i)] = Vec3<S>(S(i % 3) / 4, S(i % 2) / 4, 0);
  }
  mixed[5] = Vec3<S>(std::numeric_limits<S>::quiet_NaN(), 0, 0);
  mixed[6] = Vec3<S>(std::numeric_limits<S>::infinity(), 0, 0);
  // More points than the kernel's buffer (a simulator's per-contact report): the buffer-free hull walk.
  std::vector<Vec3<S>> many(200);
  std::array<bool, 200> many_on;
  many_on.fill(true);
  for (int i = 0; i < 200; ++i)
    many[static_cast<std::size_t>(i)] = Vec3<S>(S(0.3) * std::cos(S(0.031) * S(i)), S(0.2) * std::sin(S(0.031) * S(i)), 0);

  // Warm-up (first calls may touch lazily initialized state, e.g. in the standard library).
  unirelo::evaluate_batch(signals.data(), 0, n, tracker, p, om);
  unirelo::apply_style_batch(pm, 0, n, p, om);

  // A structure-of-arrays copy of env 0..n-1 for the SoA entry point (only the required fields
  // plus the joints; optional ones null).
  std::vector<std::uint8_t> terrain(n), corner_active(8 * static_cast<std::size_t>(n));
  std::vector<S> n_W, R_WB, h, o, p_WC, v_WR, w_WR, p_WFc, f_WS, v_WF, knee, command;
  for (const auto& s : signals) {
    auto push3 = [](std::vector<S>& d, const Vec3<S>& v) { d.insert(d.end(), {v[0], v[1], v[2]}); };
    terrain[static_cast<std::size_t>(&s - signals.data())] = static_cast<std::uint8_t>(s.terrain);
    push3(n_W, s.n_W);
    for (int k = 0; k < 9; ++k) R_WB.push_back(s.R_WB.data()[k]);
    h.push_back(s.h);
    o.push_back(s.o);
    push3(p_WC, s.p_WC);
    push3(v_WR, s.v_WR);
    push3(w_WR, s.w_WR);
    for (int i = 0; i < 8; ++i) {
      push3(p_WFc, s.p_WFc[static_cast<std::size_t>(i)]);
      corner_active[static_cast<std::size_t>(&s - signals.data()) * 8 + static_cast<std::size_t>(i)] =
          s.corner_active[static_cast<std::size_t>(i)];
    }
    for (const auto& f : s.f_WS) push3(f_WS, f);
    push3(v_WF, s.v_WF[0]);
    push3(v_WF, s.v_WF[1]);
    knee.insert(knee.end(), {s.knee[0], s.knee[1]});
    push3(command, s.command);
  }
  unirelo::BatchSignalsView<S> view;
  view.num_envs = n;
  view.terrain = terrain.data();
  view.n_W = n_W.data();
  view.R_WB = R_WB.data();
  view.h = h.data();
  view.o = o.data();
  view.p_WC = p_WC.data();
  view.v_WR = v_WR.data();
  view.w_WR = w_WR.data();
  view.p_WFc = p_WFc.data();
  view.corner_active = corner_active.data();
  view.f_WS = f_WS.data();
  view.v_WF = v_WF.data();
  view.knee = knee.data();
  view.command = command.data();
  view.num_joints = kJ;
  view.q = joints.data();
  view.qd = joints.data();
  const auto at = [&](int e) -> const StepSignals<S>& { return signals[static_cast<std::size_t>(e)]; };

  double sink = 0;
  CountingWindow w;
  for (int rep = 0; rep < 3; ++rep) {
    unirelo::evaluate_batch(signals.data(), 0, n, tracker, p, om);
    unirelo::apply_style_batch(pm, 0, n, p, om);
    unirelo::evaluate_batch(signals.data(), 0, n, tracker, p_sites, om);
    unirelo::evaluate_batch(view, 0, n, tracker, p, om);
    unirelo::evaluate_batch_by<S>(at, 0, n, tracker, p, om);
    for (int e = 0; e < n; ++e) {
      unirelo::RewardBreakdown<S> b;
      unirelo::evaluate(signals[static_cast<std::size_t>(e)], tracker, e, p, b);
      unirelo::apply_style(Vec3<S>(S(0.1), S(0.9), S(1.1)), p, b);
      const unirelo::TangentFrame<S> f = unirelo::make_tangent_frame<S>(signals[static_cast<std::size_t>(e)].n_W);
      const auto& s = signals[static_cast<std::size_t>(e)];
      const auto sup = unirelo::support_margin(f, s.p_WFc.data(), s.corner_active.data(), 8, s.p_WC, p.support,
                                               s.p_WS.data(), s.corner_active.data(), 8);
      const auto fr = unirelo::feasibility(s, sup.margin, p.feasibility);
      sink += static_cast<double>(b.total + sup.margin + fr.feas);
    }
    for (const auto* pts : {&collinear, &dup, &mixed}) {
      for (const Vec3<S>& c : {Vec3<S>(S(0.25), S(0.5), S(1)), Vec3<S>(0, 0, 0), Vec3<S>(S(0.5), S(0.125), 0)}) {
        sink += static_cast<double>(unirelo::support_margin(flat, *pts, all, 8, c).margin);
      }
    }
    sink += static_cast<double>(
        unirelo::support_margin(flat, many.data(), many_on.data(), 200, Vec3<S>(S(0.05), 0, 1)).margin);
  }
  EXPECT_EQ(w.count(), 0) << "allocations in hot paths";
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
