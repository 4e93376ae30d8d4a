// physics_test.cpp — standing, resting contact, settling, terrains, determinism, blow-up isolation,
// observation layout of the Bullet G1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using unirelo::Terrain;

// Runs `seconds` of the balance controller on env 0; returns the minimum uprightness seen.
double stand(VecEnv& env, Terrain xi, double seconds, double* min_h = nullptr) {
  std::vector<float> a(kNumJoints);
  double min_o = 1, mh = 10;
  const int steps = static_cast<int>(std::lround(seconds / 0.02));
  for (int k = 0; k < steps; ++k) {
    test::balance_action(env.signals(0), xi, a.data());
    env.step(a.data());
    min_o = std::min(min_o, env.signals(0).o);
    mh = std::min(mh, env.signals(0).h);
  }
  if (min_h) *min_h = mh;
  return min_o;
}

class G1Standing : public testing::TestWithParam<Terrain> {};

TEST_P(G1Standing, StaysUprightFiveSeconds) {
  const Terrain xi = GetParam();
  VecEnv env(test::nominal_config());
  ResetSpec spec;
  spec.terrain = xi;
  env.reset(0, spec);
  double min_h = 0;
  const double min_o = stand(env, xi, 5.0, &min_h);
  // Standing upright in world: o = n·z_B ≥ cos(slope) minus a small sway.
  EXPECT_GT(min_o, std::cos(slope_angle(xi)) - 0.05);
  EXPECT_GT(min_h, 0.65);
  EXPECT_EQ(env.blowups(), 0);
  EXPECT_FALSE(env.signals(0).fallen);
}

// Gravel is left out: the simple ankle controller cannot stand on the random heightfield.
INSTANTIATE_TEST_SUITE_P(Terrains, G1Standing, testing::Values(Terrain::kFlat, Terrain::kSlope10, Terrain::kSlope15));

TEST(G1Contact, AtRestOnFlatCornersOnGroundAndForcesCarryWeight) {
  VecEnv env(test::nominal_config());
  env.reset(0, ResetSpec{});
  (void)stand(env, Terrain::kFlat, 2.0);
  const auto& s = env.signals(0);
  for (int c = 0; c < 8; ++c) {
    EXPECT_NEAR(s.p_WFc[static_cast<std::size_t>(c)].z(), 0.0, 0.005) << "corner " << c;
    EXPECT_TRUE(s.corner_active[static_cast<std::size_t>(c)]) << "corner " << c;
  }
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& fs : s.f_WS) f += fs;
  const double mg = s.mass * 9.81;
  EXPECT_NEAR(f.z(), mg, 0.05 * mg);
  EXPECT_LT(f.head<2>().norm(), 0.05 * mg);
  // All of it on the feet (sites 0/1), none on other sites.
  EXPECT_NEAR(s.f_WS[0].z() + s.f_WS[1].z(), f.z(), 1e-6 * mg);
  EXPECT_EQ(s.num_undesired_contacts, 0);
  // Library view mirrors the signals.
  EXPECT_EQ(s.lib.num_sites, kNumSites);
  EXPECT_EQ(s.lib.num_corners, 8);
  EXPECT_NEAR((s.lib.f_WS[0] - s.f_WS[0]).norm(), 0, 1e-12);
  EXPECT_NEAR(s.lib.o, s.o, 1e-12);
  EXPECT_NEAR(s.h, s.p_WB.z(), 1e-12);  // flat: h is the pelvis height
}

// A foot on its edge touches the ground with its collision spheres' lowest points, and those are
// its support corners. The whole robot, in its default pose, rolled 50° about x and set down: the
// lower foot rests on its two inner (or outer) spheres. The corner sites, the spheres' bottoms in the
// foot's frame, are then r (1 − cos 50°) = 5.4 mm above the ground, outside the 4 mm contact band,
// so a site test would report no support at all. The corners of the touching spheres must be active
// and on the ground, and on a flat foot (the test above) corner = site.
TEST(G1Contact, AFootOnItsEdgeKeepsTheCornersOfItsTouchingSpheres) {
  for (const double roll : {0.87, -0.87}) {
    VecEnv env(test::nominal_config());
    RobotState x;
    x.p_WB = Eigen::Vector3d(0, 0, 1.0);
    x.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
    x.q = default_pose();
    env.reset_to_state(0, ResetSpec{}, x, true);
    std::vector<float> a(kNumJoints, 0.0f);
    env.step(a.data());
    const auto& s = env.signals(0);
    int active = 0;
    for (int c = 0; c < 8; ++c) {
      if (!s.corner_active[static_cast<std::size_t>(c)]) continue;
      ++active;
      EXPECT_NEAR(s.p_WFc[static_cast<std::size_t>(c)].z(), 0.0, 0.004) << "roll " << roll << " corner " << c;
    }
    EXPECT_GE(active, 2) << "roll " << roll;
    EXPECT_GT(s.lib.f_WS[0].z() + s.lib.f_WS[1].z(), 0.0) << "roll " << roll << ": a foot carries load";
  }
}

TEST(G1Contact, OnSlopeFrictionHoldsTheRobot) {
  // Standing on the 10° slope the total contact force (normal + friction) balances gravity, so the
  // friction impulses are read back correctly; the normal is the slope normal.
  VecEnv env(test::nominal_config());
  ResetSpec spec;
  spec.terrain = Terrain::kSlope10;
  env.reset(0, spec);
  (void)stand(env, Terrain::kSlope10, 2.0);
  const auto& s = env.signals(0);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& fs : s.f_WS) f += fs;
  const double mg = s.mass * 9.81, th = slope_angle(Terrain::kSlope10);
  EXPECT_NEAR(f.z(), mg, 0.05 * mg);
  EXPECT_LT(std::abs(f.x()), 0.05 * mg);
  EXPECT_NEAR((s.n_W - Eigen::Vector3d(-std::sin(th), 0, std::cos(th))).norm(), 0, 1e-12);
  // Corners lie on the plane z = tan(θ) x.
  for (const auto& c : s.p_WFc) EXPECT_NEAR(c.z(), std::tan(th) * c.x(), 0.006);
  EXPECT_NEAR(env.terrain_height(0, 1.0, 0.3), std::tan(th), 1e-12);
  // h is the distance of the pelvis origin from the plane n·p = 0 (the plane passes the origin).
  EXPECT_NEAR(s.h, s.n_W.dot(s.p_WB), 1e-9);
  EXPECT_NEAR(s.o, s.n_W.dot(s.quat_WB * Eigen::Vector3d::UnitZ()), 1e-12);
}

// The analytic gravel contacts (default) and Bullet's GJK/EPA path (analytic_gravel = false) on the
// same field: a prone robot holding its template settles at the same height within millimetres and
// the terrain carries its weight on both — on the field and 9 m out, beyond its edge, on the apron
// (the analytic path's own plane there, Bullet's plane object on the other).
TEST(G1Terrain, GravelLyingSameOnBothContactPaths) {
  for (double x_off : {0.0, 9.0}) {
    double h[2] = {0, 0};
    for (int analytic = 0; analytic < 2; ++analytic) {
      SimConfig c = test::nominal_config();
      c.templates_path = default_templates_path();
      c.bullet.analytic_gravel = analytic != 0;
      VecEnv env(c);
      ResetSpec spec;
      spec.terrain = Terrain::kGravel;
      for (int i = 0; i < env.templates().size(); ++i)
        if (env.templates()[i].posture == Posture::kProne) {
          spec.template_index = i;
          break;
        }
      env.reset(0, spec);
      if (x_off != 0) {
        RobotState x = env.state(0);
        x.p_WB.x() += x_off;
        env.reset_to_state(0, spec, x, true);
      }
      const JointArray q0 = default_pose();
      std::vector<float> a(kNumJoints);
      for (int j = 0; j < kNumJoints; ++j)
        a[static_cast<std::size_t>(j)] = static_cast<float>(
            (env.templates()[spec.template_index].q[static_cast<std::size_t>(j)] - q0[static_cast<std::size_t>(j)]) / 0.25);
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      const int steps = 100, avg = 20;
      for (int k = 0; k < steps; ++k) {
        env.step(a.data());
        if (k < steps - avg) continue;
        for (const auto& fs : env.signals(0).f_WS) f += fs / avg;
      }
      const auto& s = env.signals(0);
      const double mg = s.mass * 9.81;
      EXPECT_NEAR(f.z(), mg, 0.05 * mg) << analytic << " " << x_off;
      EXPECT_LT(f.head<2>().norm(), 0.05 * mg) << analytic << " " << x_off;
      EXPECT_GE(s.num_contact_points, 4) << analytic << " " << x_off;
      EXPECT_EQ(env.blowups(), 0);
      if (x_off != 0) {
        EXPECT_GT(s.p_WB.x(), 8.5);  // still off the field, lying on the apron
      }
      h[analytic] = s.h;
    }
    EXPECT_NEAR(h[0], h[1], 0.005) << x_off;
  }
}

TEST(G1Terrain, GravelHeightsBoundedAndMatchContacts) {
  SimConfig c = test::nominal_config();
  c.dr.enabled = true;  // randomized gravel and friction, everything else off
  c.dr.randomize_mass = c.dr.randomize_base_mass = c.dr.randomize_damping = false;
  c.dr.observation_noise = c.dr.delay = c.dr.pushes = false;
  VecEnv env(c);
  ResetSpec spec;
  spec.terrain = Terrain::kGravel;
  env.reset(0, spec);
  const auto& s = env.signals(0);
  EXPECT_GE(s.friction, 0.3);
  EXPECT_LE(s.friction, 0.6);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-3, 3);
  double lo = 1, hi = -1;
  for (int k = 0; k < 2000; ++k) {
    const double h = env.terrain_height(0, U(rng), U(rng));
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_GE(lo, -0.02);
  EXPECT_LE(hi, 0.02);
  EXPECT_GT(hi - lo, 0.02);  // really rough
  (void)stand(env, Terrain::kGravel, 1.0);
  // Active corners (sphere bottoms) sit on the heightfield surface as Bullet sees it: checks our
  // triangulation of the cells against Bullet's contact geometry.
  int active = 0;
  for (int k = 0; k < 8; ++k) {
    if (!s.corner_active[static_cast<std::size_t>(k)]) continue;
    ++active;
    const auto& p = s.p_WFc[static_cast<std::size_t>(k)];
    EXPECT_NEAR(p.z(), env.terrain_height(0, p.x(), p.y()), 0.004) << k;
  }
  EXPECT_GE(active, 3);
  EXPECT_GT(s.n_W.z(), 0.98);
  EXPECT_NEAR(s.n_W.norm(), 1.0, 1e-12);
}

TEST(G1Settle, DroppedFromRandomPosesSettleWithinThreeSeconds) {
  SimConfig c = test::nominal_config(6);
  c.num_threads = 0;
  VecEnv env(c);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> N(0, 1);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * c.num_envs));
  const JointArray qd = default_pose();
  const auto& s0 = env.signals(0);
  for (int i = 0; i < c.num_envs; ++i) {
    FallenTemplate psi;
    for (int j = 0; j < kNumJoints; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      psi.q[uj] = std::clamp(qd[uj] + 0.2 * (s0.q_upper[uj] - s0.q_lower[uj]) * U(rng), s0.q_lower[uj], s0.q_upper[uj]);
      a[static_cast<std::size_t>(i * kNumJoints + j)] = static_cast<float>((psi.q[uj] - qd[uj]) / 0.25);
    }
    psi.quat_WB = Eigen::Quaterniond(N(rng), N(rng), N(rng), N(rng)).normalized();
    env.reset_from_template(i, ResetSpec{}, psi, 0.3);
  }
  for (int k = 0; k < 150; ++k) env.step(a.data());
  EXPECT_EQ(env.blowups(), 0);
  for (int i = 0; i < c.num_envs; ++i) {
    const auto& s = env.signals(i);
    EXPECT_LT(s.v_WR.norm(), 0.05) << i;
    EXPECT_LT(s.w_WR.norm(), 0.3) << i;
    EXPECT_LT(s.h, 0.45) << i;  // lying, not standing
    for (double v : s.qd) EXPECT_LT(std::abs(v), 0.5) << i;
  }
}

TEST(G1Reset, TemplatesResetOnEveryTerrainTouchingTheSurface) {
  SimConfig c = test::nominal_config(4);
  c.templates_path = default_templates_path();
  VecEnv env(c);
  ASSERT_GT(env.templates().size(), 8);
  for (int k = 0; k < 4; ++k) {
    ResetSpec spec;
    spec.terrain = static_cast<Terrain>(k);
    spec.template_index = (5 * k + 3) % env.templates().size();
    spec.yaw = 0.7 * k;
    env.reset(k, spec);
    const auto& s = env.signals(k);
    EXPECT_EQ(s.template_index, spec.template_index);
    // Relative orientation preserved: θ_rel = acos(o).
    EXPECT_NEAR(std::acos(std::clamp(s.o, -1.0, 1.0)), env.templates()[spec.template_index].theta_rel, 0.05) << k;
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_NEAR(s.q[static_cast<std::size_t>(j)], env.templates()[spec.template_index].q[static_cast<std::size_t>(j)], 1e-9);
  }
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * 4), 0.f);
  for (int k = 0; k < 4; ++k) {
    const auto& t = env.templates()[env.signals(k).template_index];
    for (int j = 0; j < kNumJoints; ++j)
      a[static_cast<std::size_t>(k * kNumJoints + j)] = static_cast<float>((t.q[static_cast<std::size_t>(j)] - default_pose()[static_cast<std::size_t>(j)]) / 0.25);
  }
  const std::array<double, 4> h0 = {env.signals(0).h, env.signals(1).h, env.signals(2).h, env.signals(3).h};
  for (int k = 0; k < 10; ++k) env.step(a.data());
  for (int k = 0; k < 4; ++k) {
    // Placed touching: it neither drops nor jumps noticeably in 0.2 s.
    EXPECT_NEAR(env.signals(k).h, h0[static_cast<std::size_t>(k)], 0.03) << k;
    EXPECT_GT(env.signals(k).num_contact_points, 0) << k;
  }
  EXPECT_EQ(env.blowups(), 0);
}

// Full DR on, mixed terrains, random actions: bitwise identical with 1 and 2 threads.
std::vector<float> run_trajectory(int threads, std::vector<double>* state) {
  SimConfig c;
  c.num_envs = 8;
  c.num_threads = threads;
  c.seed = 42;
  c.templates_path = default_templates_path();
  c.log_blowups = false;
  VecEnv env(c);
  for (int i = 0; i < 8; ++i) {
    ResetSpec spec;
    spec.terrain = static_cast<Terrain>(i % 4);
    spec.template_index = i % 2 == 0 ? -1 : i;
    spec.command = Eigen::Vector3d(0.5, 0, 0.1 * i);
    env.reset(i, spec);
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> U(-1.f, 1.f);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * 8));
  std::vector<float> obs;
  for (int k = 0; k < 60; ++k) {
    for (auto& x : a) x = U(rng);
    env.step(a.data());
    obs.insert(obs.end(), env.observations(), env.observations() + kObsDim * 8);
  }
  for (int i = 0; i < 8; ++i) {
    const auto& s = env.signals(i);
    state->insert(state->end(), s.q.begin(), s.q.end());
    state->insert(state->end(), s.qd.begin(), s.qd.end());
    for (const auto& f : s.f_WS) state->insert(state->end(), f.data(), f.data() + 3);
    state->insert(state->end(), s.p_WC.data(), s.p_WC.data() + 3);
  }
  return obs;
}

TEST(G1Determinism, SameSeedSameTrajectoryWhateverTheThreadCount) {
  std::vector<double> s1, s2;
  const auto o1 = run_trajectory(1, &s1);
  const auto o2 = run_trajectory(2, &s2);
  ASSERT_EQ(o1.size(), o2.size());
  ASSERT_EQ(s1.size(), s2.size());
  EXPECT_EQ(std::memcmp(o1.data(), o2.data(), o1.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(s1.data(), s2.data(), s1.size() * sizeof(double)), 0);
}

TEST(G1BlowUp, NanActionResetsOnlyThatEnv) {
  auto make = [] {
    SimConfig c = test::nominal_config(3);
    c.num_threads = 2;
    return c;
  };
  VecEnv ref(make()), env(make());
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * 3), 0.1f);
  for (int k = 0; k < 5; ++k) {
    ref.step(a.data());
    env.step(a.data());
  }
  std::vector<float> bad = a;
  bad[static_cast<std::size_t>(kNumJoints * 1 + 7)] = std::numeric_limits<float>::quiet_NaN();
  ref.step(a.data());
  env.step(bad.data());
  EXPECT_EQ(env.blowups(), 1);
  EXPECT_TRUE(env.blew_up(1));
  EXPECT_FALSE(env.blew_up(0));
  EXPECT_FALSE(env.blew_up(2));
  EXPECT_EQ(env.signals(1).step, 0);  // reset
  EXPECT_EQ(env.signals(1).t, 0.0);
  for (int i : {0, 2}) {
    EXPECT_EQ(std::memcmp(env.signals(i).q.data(), ref.signals(i).q.data(), sizeof(double) * kNumJoints), 0);
    EXPECT_EQ(std::memcmp(env.observations() + i * kObsDim, ref.observations() + i * kObsDim, sizeof(float) * kObsDim), 0);
  }
  // A state blow-up (velocity poked to NaN) is caught the same way.
  env.debug_poke_joint_velocity(2, 3, std::numeric_limits<double>::quiet_NaN());
  env.step(a.data());
  EXPECT_EQ(env.blowups(), 2);
  EXPECT_TRUE(env.blew_up(2));
  EXPECT_FALSE(env.blew_up(1));
  for (const auto& v : env.signals(2).qd) EXPECT_TRUE(std::isfinite(v));
}

TEST(G1Limits, EveryJointLimitHolds) {
  // Targets 1 rad beyond every upper (env 0) and lower (env 1) limit, robot lying on its back: all
  // 29 limit constraints must act (Bullet drops constraints of links without a collider, which
  // once let the waist roll reach 2 rad).
  VecEnv env(test::nominal_config(2));
  FallenTemplate psi;
  psi.q = default_pose();
  psi.quat_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-1.5708, Eigen::Vector3d::UnitY()));
  env.reset_from_template(0, ResetSpec{}, psi, 0.05);
  env.reset_from_template(1, ResetSpec{}, psi, 0.05);
  const auto& s0 = env.signals(0);
  const JointArray qd = default_pose();
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints));
  JointArray lo{}, hi{};
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const double mid = 0.5 * (s0.q_lower[uj] + s0.q_upper[uj]), half = 0.5 * (s0.q_upper[uj] - s0.q_lower[uj]) / 0.9;
    lo[uj] = mid - half;
    hi[uj] = mid + half;
    a[uj] = static_cast<float>((hi[uj] + 1.0 - qd[uj]) / 0.25);
    a[static_cast<std::size_t>(kNumJoints) + uj] = static_cast<float>((lo[uj] - 1.0 - qd[uj]) / 0.25);
  }
  for (int k = 0; k < 50; ++k) env.step(a.data());
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    // Slack: with all 29 limits and the ground contacts active at once the 10 solver iterations
    // leave a few centimetres of violation; a dropped constraint overshoots by radians.
    EXPECT_LT(env.signals(0).q[uj], hi[uj] + 0.1) << joint_names()[uj];
    EXPECT_GT(env.signals(1).q[uj], lo[uj] - 0.1) << joint_names()[uj];
  }
  EXPECT_EQ(env.blowups(), 0);
}

TEST(G1Robustness, RandomActionsWithFullDrNeverExplode) {
  // 8 envs, 2 per terrain, half standing and half from templates, full DR (pushes included), actions
  // uniform in [-2, 2] (targets up to 0.5 rad off the default pose), 3 s.
  SimConfig c;
  c.num_envs = 8;
  c.num_threads = 0;
  c.seed = 9;
  c.templates_path = default_templates_path();
  c.dr.push_interval_s = 0.5;
  if (const char* m = std::getenv("G1SIM_LIMIT_MARGIN")) c.bullet.limit_margin = std::atof(m);
  VecEnv env(c);
  for (int i = 0; i < c.num_envs; ++i) {
    ResetSpec spec;
    spec.terrain = static_cast<Terrain>(i % 4);
    spec.template_index = i < 4 ? -1 : (7 * i) % env.templates().size();
    env.reset(i, spec);
  }
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<float> U(-2.f, 2.f);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * c.num_envs));
  for (int k = 0; k < 150; ++k) {
    for (auto& x : a) x = U(rng);
    env.step(a.data());
    for (int i = 0; i < c.num_envs; ++i) {
      const auto& s = env.signals(i);
      ASSERT_TRUE(s.p_WB.allFinite() && s.v_WR.allFinite()) << i;
      ASSERT_LT(s.v_WR.norm(), 10.0) << "env " << i << " step " << k;
      for (int j = 0; j < kNumJoints; ++j) {
        // Joints stay within their URDF limits up to transient overshoot under impacts (0.25 rad; a dropped limit constraint overshoots by radians, see G1Limits).
        const auto uj = static_cast<std::size_t>(j);
        const double mid = 0.5 * (s.q_lower[uj] + s.q_upper[uj]), half = 0.5 * (s.q_upper[uj] - s.q_lower[uj]) / 0.9;
        ASSERT_GE(s.q[uj], mid - half - 0.25) << "joint " << j << " env " << i << " step " << k << " qd " << s.qd[uj];
        ASSERT_LE(s.q[uj], mid + half + 0.25) << "joint " << j << " env " << i << " step " << k << " qd " << s.qd[uj] << " tau " << s.tau[uj] << " target " << s.q_target[uj];
      }
      for (const auto& f : s.f_WS) ASSERT_TRUE(f.allFinite());
    }
  }
  EXPECT_EQ(env.blowups(), 0);
  const float* o = env.observations();
  for (int i = 0; i < kObsDim * c.num_envs; ++i) ASSERT_TRUE(std::isfinite(o[i]));
}

TEST(G1Observation, LayoutNewestFirstAndMatchesSignals) {
  VecEnv env(test::nominal_config());
  ResetSpec spec;
  spec.command = Eigen::Vector3d(0.3, -0.2, 0.1);
  env.reset(0, spec);
  const float* o = env.observations();
  // After reset all frames are the reset frame.
  for (int h = 1; h < kHistory; ++h)
    for (int i = 0; i < kFrameDim; ++i) EXPECT_EQ(o[h * kFrameDim + i], o[i]);
  std::vector<float> a(kNumJoints, 0.f);
  a[3] = 0.4f;
  env.step(a.data());
  std::vector<float> frame0(o, o + kFrameDim);
  env.step(a.data());
  for (int i = 0; i < kFrameDim; ++i) EXPECT_EQ(o[kFrameDim + i], frame0[static_cast<std::size_t>(i)]);
  const auto& s = env.signals(0);
  const JointArray qd = default_pose();
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_FLOAT_EQ(o[kObsQ + j], static_cast<float>(s.q[static_cast<std::size_t>(j)] - qd[static_cast<std::size_t>(j)]));
    EXPECT_FLOAT_EQ(o[kObsQd + j], static_cast<float>(s.qd[static_cast<std::size_t>(j)]));
    EXPECT_FLOAT_EQ(o[kObsPrevAction + j], a[static_cast<std::size_t>(j)]);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(o[kObsGb + i], static_cast<float>(s.g_b[i]));
    EXPECT_FLOAT_EQ(o[kObsWb + i], static_cast<float>(s.w_b[i]));
    EXPECT_FLOAT_EQ(o[kObsCommand + i], static_cast<float>(spec.command[i]));
  }
  // g_b is gravity in the base frame, computed independently from the orientation.
  EXPECT_NEAR((s.g_b - s.quat_WB.inverse() * Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR(s.o, (s.quat_WB * Eigen::Vector3d::UnitZ()).z(), 1e-12);
  // Knee signals are joints 3 and 9.
  EXPECT_EQ(s.knee[0], s.q[3]);
  EXPECT_EQ(s.knee[1], s.q[9]);
  EXPECT_EQ(s.prev_action[3], static_cast<double>(0.4f));
  EXPECT_EQ(s.action[3], static_cast<double>(0.4f));
}

TEST(G1Observation, DelayShowsAnOlderFrame) {
  SimConfig c = test::nominal_config();
  c.dr.enabled = true;
  c.dr.randomize_mass = c.dr.randomize_base_mass = c.dr.randomize_damping = c.dr.randomize_friction = false;
  c.dr.observation_noise = c.dr.pushes = false;
  c.dr.delay = true;
  c.dr.max_delay_steps = 1;
  VecEnv env(c);
  // Find a reset whose sampled delay is 1.
  std::uint64_t seed = 1;
  for (; seed < 50; ++seed) {
    ResetSpec spec;
    spec.seed = seed;
    env.reset(0, spec);
    if (env.signals(0).delay_steps == 1) break;
  }
  ASSERT_EQ(env.signals(0).delay_steps, 1);
  std::vector<float> a(kNumJoints, 0.f), b(kNumJoints, 0.f);
  a[0] = 0.5f;
  b[0] = -0.5f;
  env.step(a.data());
  env.step(b.data());
  // Newest observed frame is one control step old: its "previous action" block is a, not b.
  EXPECT_EQ(env.observations()[kObsPrevAction], 0.5f);
  EXPECT_EQ(env.signals(0).action[0], -0.5);
}

TEST(G1Signals, FootVelocityAndCoMVelocityMatchFiniteDifferences) {
  VecEnv env(test::nominal_config());
  std::vector<float> a(kNumJoints, 0.f);
  for (int j = 0; j < kNumJoints; ++j) a[static_cast<std::size_t>(j)] = 0.8f * std::sin(1.3f * j);
  env.step(a.data());
  const auto& s = env.signals(0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d p0 = s.p_WK[0], c0 = s.p_WC, b0 = s.p_WB;
    const Eigen::Vector3d v0 = s.v_WF[0], vc0 = s.v_WC, vb0 = s.v_WR;
    env.step(a.data());
    // Midpoint rule over one control step (20 ms): first-order agreement.
    const double dt = 0.02;
    EXPECT_NEAR(((s.p_WK[0] - p0) / dt - 0.5 * (v0 + s.v_WF[0])).norm(), 0, 0.05 + 0.1 * v0.norm()) << k;
    EXPECT_NEAR(((s.p_WC - c0) / dt - 0.5 * (vc0 + s.v_WC)).norm(), 0, 0.05 + 0.1 * vc0.norm()) << k;
    EXPECT_NEAR(((s.p_WB - b0) / dt - 0.5 * (vb0 + s.v_WR)).norm(), 0, 0.05 + 0.1 * vb0.norm()) << k;
  }
}

}  // namespace

namespace {

// The domain randomization's ranges at their boundaries: every draw of a reset lies inside the
// documented range (DomainRandomization), the draws reach close to both ends, and with the
// randomization off every episode gets the nominal value.
TEST(G1Randomization, ResetDrawsStayInsideTheirRangesAndReachBothEnds) {
  SimConfig c;
  c.num_envs = 2;
  c.num_threads = 1;
  c.seed = 3;
  c.templates_path = default_templates_path();
  c.dr.pushes = false;
  auto draw = [&](bool enabled, int n) {
    SimConfig cc = c;
    cc.dr.enabled = enabled;
    VecEnv env(cc);
    struct Draws {
      std::vector<double> mu_flat, mu_gravel, mass;
      std::vector<int> delay;
    } d;
    for (int k = 0; k < n; ++k) {
      ResetSpec flat, gravel;
      flat.seed = gravel.seed = static_cast<std::uint64_t>(k + 1);
      gravel.terrain = Terrain::kGravel;
      env.reset(0, flat);
      env.reset(1, gravel);
      d.mu_flat.push_back(env.signals(0).friction);
      d.mu_gravel.push_back(env.signals(1).friction);
      d.mass.push_back(env.signals(0).mass);
      d.delay.push_back(env.signals(0).delay_steps);
    }
    return d;
  };
  const auto nominal = draw(false, 3);
  const double M = nominal.mass[0];
  ASSERT_GT(M, 20.0);
  for (int k = 0; k < 3; ++k) {  // off: the nominal model every time
    EXPECT_EQ(nominal.mu_flat[static_cast<std::size_t>(k)], 1.0);
    EXPECT_DOUBLE_EQ(nominal.mu_gravel[static_cast<std::size_t>(k)], 0.45);  // midpoint of the paper's U(0.3, 0.6)
    EXPECT_EQ(nominal.mass[static_cast<std::size_t>(k)], M);
    EXPECT_EQ(nominal.delay[static_cast<std::size_t>(k)], 0);
  }
  const auto d = draw(true, 200);
  const DomainRandomization& dr = c.dr;
  auto minmax = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return std::make_pair(*lo, *hi);
  };
  const auto [mf_lo, mf_hi] = minmax(d.mu_flat);
  EXPECT_GE(mf_lo, dr.friction[0]);
  EXPECT_LE(mf_hi, dr.friction[1]);
  // 200 uniform draws over a width of 0.75: both ends within 3 % of the width (p(miss) ≈ 2e-3 each)
  EXPECT_LT(mf_lo, dr.friction[0] + 0.03 * 0.75);
  EXPECT_GT(mf_hi, dr.friction[1] - 0.03 * 0.75);
  const auto [mg_lo, mg_hi] = minmax(d.mu_gravel);
  EXPECT_GE(mg_lo, dr.gravel_friction[0]);
  EXPECT_LE(mg_hi, dr.gravel_friction[1]);
  EXPECT_LT(mg_lo, dr.gravel_friction[0] + 0.03 * 0.3);
  EXPECT_GT(mg_hi, dr.gravel_friction[1] - 0.03 * 0.3);
  // mass: every link scaled by U(0.9, 1.1) plus U(−1, 3) kg on the pelvis
  const auto [m_lo, m_hi] = minmax(d.mass);
  EXPECT_GE(m_lo, dr.mass_scale[0] * M + dr.added_base_mass[0]);
  EXPECT_LE(m_hi, dr.mass_scale[1] * M + dr.added_base_mass[1]);
  EXPECT_GT(m_hi - m_lo, 2.0);  // the payload alone spans 4 kg
  const int zero = static_cast<int>(std::count(d.delay.begin(), d.delay.end(), 0));
  const int one = static_cast<int>(std::count(d.delay.begin(), d.delay.end(), 1));
  EXPECT_EQ(zero + one, 200) << "delay in {0, .., max_delay_steps = 1}";
  EXPECT_GT(zero, 60);
  EXPECT_GT(one, 60);
}

}  // namespace
