// regression_test.cpp — a golden trajectory hash: the simulator's trajectories must not change
// when its code is reorganised. 16 envs (prone, supine, side template and standing, each on the four
// terrains) with full domain randomization step 100 control steps under a fixed random action
// sequence; the positions and velocities, the observations and (separately) every signal but the
// fall flag are hashed bit for bit.
//
// The expected values were recorded from the code before the task/physics split, with Bullet's own
// gravel contacts (SimConfig::bullet.analytic_gravel = false, kept for this); a second set pins the
// default analytic gravel contacts, which change the gravel envs' trajectories (and so the hashes).
// If a change is *meant* to alter trajectories, say so in the commit and record the new values (the
// test prints them on failure).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "sim_test_util.hpp"

namespace {

using namespace g1sim;
using unirelo::Terrain;

// FNV-1a over raw bytes: any change in any bit of any value changes the hash.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= p[i];
      h *= 0x100000001b3ULL;
    }
  }
  void add(const Eigen::Vector3d& v) { add(v.data(), sizeof(double) * 3); }
  void add_scalar(double x) { add(&x, sizeof x); }
  void add_int(long x) { add(&x, sizeof x); }
};

// Every signal the reward pipeline and the recorders read, except `fallen` (its rule changed on
// purpose), through both the simulator's names and the library's view.
void hash_signals(Fnv1a& h, const EnvSignals& s) {
  const unirelo::StepSignals<double>& L = s.lib;
  const std::size_t joints = sizeof(double) * kNumJoints;
  h.add(s.tau.data(), joints);
  h.add(s.q_target.data(), joints);
  h.add(s.action.data(), joints);
  h.add(s.prev_action.data(), joints);
  for (const Eigen::Vector3d* v : {&s.w_b, &s.g_b, &s.p_WC, &s.v_WC}) h.add(*v);
  h.add_scalar(s.mass);
  h.add(s.n_W);
  for (double x : {s.terrain_height_under_base, s.h, s.o, s.friction}) h.add_scalar(x);
  for (std::size_t c = 0; c < 8; ++c) {
    h.add(s.p_WFc[c]);
    h.add_int(s.corner_active[c]);
    h.add(L.p_WFc[c]);
    h.add_int(L.corner_active[c]);
  }
  for (std::size_t f = 0; f < 2; ++f) {
    h.add(s.v_WF[f]);
    h.add_scalar(s.knee[f]);
    h.add(L.v_WF[f]);
    h.add_scalar(L.knee[f]);
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(kNumSites); ++k) {
    h.add(s.p_WS[k]);
    h.add(s.f_WS[k]);
    h.add_int(s.site_contact[k]);
    h.add(L.p_WS[k]);
    h.add(L.f_WS[k]);
  }
  for (const auto& p : s.p_WK) h.add(p);
  for (long x : {static_cast<long>(s.num_undesired_contacts), static_cast<long>(s.undesired_contact_mask),
                 static_cast<long>(s.contact_mask), static_cast<long>(s.num_contact_points), static_cast<long>(s.step)})
    h.add_int(x);
  h.add_scalar(s.t);
  for (long x : {static_cast<long>(s.timed_out), static_cast<long>(s.blew_up), static_cast<long>(s.template_index),
                 static_cast<long>(s.delay_steps)})
    h.add_int(x);
  h.add(L.R_WB.data(), sizeof(double) * 9);
  h.add(L.g_W);
  h.add_scalar(L.h);
  h.add_scalar(L.o);
  for (const Eigen::Vector3d* v : {&L.p_WC, &L.v_WR, &L.w_WR, &L.command}) h.add(*v);
  for (long x : {static_cast<long>(L.num_sites), static_cast<long>(L.num_corners), static_cast<long>(L.num_undesired_contacts)})
    h.add_int(x);
  for (const double* a : {L.q, L.qd, L.tau, L.action, L.prev_action, L.q_lower, L.q_upper}) h.add(a, joints);
}

int first_template(const TemplateSet& t, Posture p) {
  for (int i = 0; i < t.size(); ++i)
    if (t[i].posture == p && t[i].made_on == Terrain::kFlat) return i;
  for (int i = 0; i < t.size(); ++i)
    if (t[i].posture == p) return i;
  return -1;
}

struct Hashes {
  std::uint64_t state = 0, obs = 0, signals = 0;
  int blowups = 0;
};

Hashes run_golden(bool analytic_gravel) {
  SimConfig c;
  c.bullet.analytic_gravel = analytic_gravel;
  c.num_envs = 16;
  c.num_threads = 1;
  c.seed = 1234;
  c.templates_path = default_templates_path();
  c.log_blowups = false;
  c.dr.push_interval_s = 0.5;  // several pushes inside the 2 s
  VecEnv env(c);
  const int starts[4] = {first_template(env.templates(), Posture::kProne),
                         first_template(env.templates(), Posture::kSupine),
                         first_template(env.templates(), Posture::kSide), -1};
  for (int i = 0; i < c.num_envs; ++i) {
    ResetSpec spec;
    spec.terrain = static_cast<Terrain>(i % 4);
    spec.template_index = starts[i / 4];
    spec.command = Eigen::Vector3d(0.2 * (i % 3), -0.1, 0.05 * (i % 2));
    env.reset(i, spec);
  }
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<float> U(-1.5f, 1.5f);
  std::vector<float> a(static_cast<std::size_t>(kNumJoints * c.num_envs));
  Fnv1a hs, ho, hg;
  for (int k = 0; k < 100; ++k) {
    for (auto& x : a) x = U(rng);
    env.step(a.data());
    for (int i = 0; i < c.num_envs; ++i) {
      const auto& s = env.signals(i);
      hs.add(s.p_WB);
      hs.add(s.quat_WB.coeffs().data(), sizeof(double) * 4);
      hs.add(s.v_WR);
      hs.add(s.w_WR);
      hs.add(s.q.data(), sizeof(double) * kNumJoints);
      hs.add(s.qd.data(), sizeof(double) * kNumJoints);
      hash_signals(hg, s);
    }
    ho.add(env.observations(), sizeof(float) * kObsDim * static_cast<std::size_t>(c.num_envs));
  }
  return {hs.h, ho.h, hg.h, env.blowups()};
}

TEST(G1Golden, TrajectoryHashUnchanged) {
  // Recorded from the code before the task/physics split: state and observations from the code the
  // test was added to, signals from the get-up hooks commit (the first with contact_mask) by the
  // same hashing compiled against that commit's sources. The signals hash was recorded again when the
  // sole corners became their collision spheres' lowest points (a tilted foot's support; states and
  // observations unchanged).
  constexpr std::uint64_t kStateHash = 0x69ce4038e0219a32ULL;
  constexpr std::uint64_t kObsHash = 0x4d4badb37bb6913bULL;
  constexpr std::uint64_t kSignalsHash = 0xcc9db32089dfb337ULL;
  const Hashes h = run_golden(false);
  std::printf("state hash 0x%016llx, observation hash 0x%016llx, signals hash 0x%016llx, blow-ups %d\n",
              static_cast<unsigned long long>(h.state), static_cast<unsigned long long>(h.obs),
              static_cast<unsigned long long>(h.signals), h.blowups);
  EXPECT_EQ(h.state, kStateHash);
  EXPECT_EQ(h.obs, kObsHash);
  EXPECT_EQ(h.signals, kSignalsHash);
}

TEST(G1Golden, AnalyticGravelTrajectoryHash) {
  // Recorded when the analytic gravel contacts became the default (the flat and slope envs are the
  // same as above; the gravel envs follow the analytic contacts). Signals recorded again with the
  // sphere corners.
  constexpr std::uint64_t kStateHash = 0x8e17ba4243acc9c0ULL;
  constexpr std::uint64_t kObsHash = 0x658c72c8b4fa83f5ULL;
  constexpr std::uint64_t kSignalsHash = 0x8af1a068127496c7ULL;
  const Hashes h = run_golden(true);
  std::printf("analytic gravel: state hash 0x%016llx, observation hash 0x%016llx, signals hash 0x%016llx, blow-ups %d\n",
              static_cast<unsigned long long>(h.state), static_cast<unsigned long long>(h.obs),
              static_cast<unsigned long long>(h.signals), h.blowups);
  EXPECT_EQ(h.state, kStateHash);
  EXPECT_EQ(h.obs, kObsHash);
  EXPECT_EQ(h.signals, kSignalsHash);
  EXPECT_EQ(h.blowups, 0);
}

TEST(G1Golden, RunTwiceSameHash) {
  // The hash itself is deterministic (no uninitialised bytes, no address-dependent state).
  const Hashes a = run_golden(true), b = run_golden(true);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.signals, b.signals);
}

}  // namespace
