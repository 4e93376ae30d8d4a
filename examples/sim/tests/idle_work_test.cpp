// idle_work_test.cpp — the two pieces of idle Bullet work left out (SimConfig::bullet:
// skip_motion_prediction, cull_separated_pairs) change nothing: trajectories, observations and
// contact forces are bit for bit those of Bullet's full step, while pairs really are culled. Also the
// box–plane bound the culling rests on, against a brute-force minimum over the box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "idle_work.hpp"
#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using unirelo::Terrain;

// Brute force: n·p − c at many points of the box (its 8 corners among them) and the smallest.
double brute_min(const btVector3& lo, const btVector3& hi, const btVector3& n, double c, std::mt19937_64& rng,
                 double& at_corners) {
  at_corners = 1e300;
  for (int k = 0; k < 8; ++k) {
    const btVector3 p((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    at_corners = std::min(at_corners, static_cast<double>(n.dot(p)) - c);
  }
  std::uniform_real_distribution<double> U(0, 1);
  double m = 1e300;
  for (int k = 0; k < 200; ++k) {
    const btVector3 p(lo.x() + U(rng) * (hi.x() - lo.x()), lo.y() + U(rng) * (hi.y() - lo.y()),
                      lo.z() + U(rng) * (hi.z() - lo.z()));
    m = std::min(m, static_cast<double>(n.dot(p)) - c);
  }
  return m;
}

TEST(IdleWork, BoxPlaneBoundIsTheCornerMinimum) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(-2, 2), E(0, 0.5);
  for (int trial = 0; trial < 500; ++trial) {
    btVector3 n(N(rng), N(rng), N(rng));
    if (trial % 5 == 0) n = btVector3(0, 0, 1);  // the flat terrain
    if (trial % 7 == 0) n = btVector3(-std::sin(0.26), 0, std::cos(0.26));  // a 15° slope
    n.normalize();
    const btVector3 lo(U(rng), U(rng), U(rng));
    const btVector3 hi = lo + btVector3(E(rng), E(rng), trial % 11 == 0 ? 0 : E(rng));  // some flat boxes
    const double c = U(rng);
    double corners = 0;
    const double inside = brute_min(lo, hi, n, c, rng, corners);
    const double bound = detail::box_plane_lower_bound(lo, hi, n, c);
    EXPECT_NEAR(bound, corners, 1e-12) << trial;
    EXPECT_LE(bound, inside + 1e-12) << trial;
  }
}

struct Trace {
  std::vector<double> state;  // every env's q, q̇, pose and velocities after every step
  std::vector<float> obs;
  std::vector<double> forces;  // site contact forces
  std::vector<int> contacts;
  VecEnv::ContactRowStats stats;
  int blowups = 0;
};

int first_of(const TemplateSet& t, Posture p) {
  for (int i = 0; i < t.size(); ++i)
    if (t[i].posture == p) return i;
  return -1;
}

// Prone, supine, side and standing starts on flat, both slopes and gravel (Bullet's gravel contacts,
// whose apron is a plane too), full domain randomization with pushes, random actions: robots fall,
// roll and lift limbs, so pairs go in and out of reach.
Trace run(bool skip_prediction, bool cull) {
  SimConfig c;
  c.num_envs = 16;
  c.num_threads = 1;
  c.seed = 99;
  c.templates_path = default_templates_path();
  c.log_blowups = false;
  c.dr.push_interval_s = 0.4;
  c.bullet.analytic_gravel = false;
  c.bullet.skip_motion_prediction = skip_prediction;
  c.bullet.cull_separated_pairs = cull;
  VecEnv env(c);
  const int starts[4] = {first_of(env.templates(), Posture::kProne), first_of(env.templates(), Posture::kSupine),
                         first_of(env.templates(), Posture::kSide), -1};
  for (int i = 0; i < c.num_envs; ++i) {
    ResetSpec spec;
    spec.terrain = static_cast<Terrain>(i % 4);
    spec.template_index = starts[i / 4];
    env.reset(i, spec);
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> U(-1.5f, 1.5f);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * c.num_envs));
  Trace r;
  for (int k = 0; k < 60; ++k) {
    for (auto& x : a) x = U(rng);
    env.step(a.data());
    for (int i = 0; i < c.num_envs; ++i) {
      const auto& s = env.signals(i);
      r.state.insert(r.state.end(), s.q.begin(), s.q.end());
      r.state.insert(r.state.end(), s.qd.begin(), s.qd.end());
      for (const Eigen::Vector3d* v : {&s.p_WB, &s.v_WR, &s.w_WR}) r.state.insert(r.state.end(), v->data(), v->data() + 3);
      r.state.insert(r.state.end(), s.quat_WB.coeffs().data(), s.quat_WB.coeffs().data() + 4);
      for (const auto& f : s.f_WS) r.forces.insert(r.forces.end(), f.data(), f.data() + 3);
      r.contacts.push_back(s.num_contact_points);
      r.contacts.push_back(static_cast<int>(s.contact_mask));
    }
    r.obs.insert(r.obs.end(), env.observations(), env.observations() + kObsDim * c.num_envs);
  }
  r.stats = env.contact_row_stats();
  r.blowups = env.blowups();
  return r;
}

template <typename T>
bool same_bits(const std::vector<T>& x, const std::vector<T>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(T) * x.size()) == 0;
}

TEST(IdleWork, LeavingItOutChangesNoBit) {
  const Trace full = run(false, false);
  ASSERT_FALSE(full.state.empty());
  EXPECT_EQ(full.stats.culled_pairs, 0);
  for (const auto& [skip, cull] : {std::pair{true, false}, std::pair{false, true}, std::pair{true, true}}) {
    const Trace r = run(skip, cull);
    EXPECT_TRUE(same_bits(r.state, full.state)) << skip << cull;
    EXPECT_TRUE(same_bits(r.obs, full.obs)) << skip << cull;
    EXPECT_TRUE(same_bits(r.forces, full.forces)) << skip << cull;
    EXPECT_EQ(r.contacts, full.contacts) << skip << cull;
    EXPECT_EQ(r.blowups, full.blowups);
    EXPECT_EQ(r.stats.factored_rows, full.stats.factored_rows);
    if (cull) {
      // The culling acted, and not on everything: both kinds of pair occurred.
      EXPECT_GT(r.stats.culled_pairs, 1000) << skip;
      EXPECT_GT(r.stats.narrow_phase_pairs, 1000) << skip;
    } else {
      EXPECT_EQ(r.stats.culled_pairs, 0);
    }
  }
}

// A standing robot on flat ground: the links far above the floor are culled, the feet are not, and
// a robot held one metre above the floor has every link-plane pair culled once its manifolds empty.
TEST(IdleWork, CullsLinksOutOfReachOnly) {
  SimConfig c = test::nominal_config();
  VecEnv env(c);
  ResetSpec spec;
  env.reset(0, spec);
  std::vector<float> a(kNumJoints);
  for (int k = 0; k < 10; ++k) {
    test::balance_action(env.signals(0), Terrain::kFlat, a.data());
    env.step(a.data());
  }
  const auto s0 = env.contact_row_stats();
  EXPECT_GT(s0.culled_pairs, 0);
  EXPECT_GT(s0.narrow_phase_pairs, 0);
  EXPECT_GT(s0.culled_pairs, s0.narrow_phase_pairs);  // most of a standing robot is far from the floor
  RobotState x = env.state(0);
  x.p_WB.z() += 1.0;
  x.v_WB.setZero();
  x.w_WB.setZero();
  env.reset_to_state(0, spec, x, false);
  env.step(a.data());  // the feet's manifolds lose their points in this step
  const auto s1 = env.contact_row_stats();
  env.step(a.data());
  const auto s2 = env.contact_row_stats();
  EXPECT_EQ(s2.narrow_phase_pairs, s1.narrow_phase_pairs);  // nothing went to the narrow phase
  EXPECT_GT(s2.culled_pairs, s1.culled_pairs);
  EXPECT_EQ(env.signals(0).num_contact_points, 0);
}

}  // namespace
