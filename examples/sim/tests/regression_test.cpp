// regression_test.cpp — a golden trajectory hash: the simulator's trajectories must not change
// when its code is reorganised. 16 envs (prone, supine, side template and standing, each on the four
// terrains) with full domain randomization step 100 control steps under a fixed random action
// sequence; the positions and velocities (and, separately, the observations) are hashed bit for bit.
//
// The expected values were recorded from the code before the task/physics split. If a change is
// *meant* to alter trajectories, say so in the commit and record the new values (the test prints
// them on failure).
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
};

int first_template(const TemplateSet& t, Posture p) {
  for (int i = 0; i < t.size(); ++i)
    if (t[i].posture == p && t[i].made_on == Terrain::kFlat) return i;
  for (int i = 0; i < t.size(); ++i)
    if (t[i].posture == p) return i;
  return -1;
}

struct Hashes {
  std::uint64_t state = 0, obs = 0;
  int blowups = 0;
};

Hashes run_golden() {
  SimConfig c;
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
  Fnv1a hs, ho;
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
    }
    ho.add(env.observations(), sizeof(float) * kObsDim * static_cast<std::size_t>(c.num_envs));
  }
  return {hs.h, ho.h, env.blowups()};
}

TEST(G1Golden, TrajectoryHashUnchanged) {
  // Recorded from the code before the task/physics split (commit "test: golden trajectory hash").
  constexpr std::uint64_t kStateHash = 0x69ce4038e0219a32ULL;
  constexpr std::uint64_t kObsHash = 0x4d4badb37bb6913bULL;
  const Hashes h = run_golden();
  std::printf("state hash 0x%016llx, observation hash 0x%016llx, blow-ups %d\n",
              static_cast<unsigned long long>(h.state), static_cast<unsigned long long>(h.obs), h.blowups);
  EXPECT_EQ(h.state, kStateHash);
  EXPECT_EQ(h.obs, kObsHash);
}

TEST(G1Golden, RunTwiceSameHash) {
  // The hash itself is deterministic (no uninitialised bytes, no address-dependent state).
  const Hashes a = run_golden(), b = run_golden();
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.obs, b.obs);
}

}  // namespace
