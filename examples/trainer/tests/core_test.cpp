// core_test.cpp — torch-free pieces: config parsing/validation, GAE, running normalizer, replay
// buffer, checkpoint container (truncation, corruption, atomic replacement).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "trainer/checkpoint.hpp"
#include "trainer/config.hpp"
#include "trainer/rl_core.hpp"

namespace {

using namespace trainer;

std::string tmp_dir() {
  auto d = std::filesystem::temp_directory_path() / ("unirelo_core_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

TEST(TrainerConfig, DefaultsMatchPaper) {
  const TrainConfig c;
  EXPECT_DOUBLE_EQ(c.ppo.lr, 3e-4);
  EXPECT_DOUBLE_EQ(c.ppo.clip, 0.2);
  EXPECT_DOUBLE_EQ(c.ppo.lam, 0.95);
  EXPECT_DOUBLE_EQ(c.ppo.gamma, 0.99);
  EXPECT_EQ(c.policy.actor_hidden, (std::vector<int>{512, 256, 128}));
}

TEST(TrainerConfig, ParsesNestedAndDotted) {
  const auto c = parse_config("variant: hard-gated\nppo:\n  lr: 1.0e-3\n  epochs: 3\npolicy.actor_hidden: [64, 32]\n"
                              "command:\n  vx: [-0.2, 0.4]\n",
                              "x.yaml");
  EXPECT_EQ(c.variant, Variant::kHardGated);
  EXPECT_DOUBLE_EQ(c.ppo.lr, 1e-3);
  EXPECT_EQ(c.ppo.epochs, 3);
  EXPECT_EQ(c.policy.actor_hidden, (std::vector<int>{64, 32}));
  EXPECT_DOUBLE_EQ(c.command.vx[0], -0.2);
}

void expect_error(const std::string& yaml, const std::vector<std::string>& fragments) {
  try {
    (void)parse_config(yaml, "bad.yaml");
    FAIL() << "no error for: " << yaml;
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    for (const auto& f : fragments) EXPECT_NE(m.find(f), std::string::npos) << m << " lacks " << f;
  }
}

TEST(TrainerConfig, ErrorsNameFileKeyAndValue) {
  expect_error("ppo:\n  lrr: 0.1\n", {"bad.yaml", "ppo.lrr", "unknown key", "0.1"});
  expect_error("ppo:\n  lr: fast\n", {"bad.yaml", "ppo.lr", "fast"});
  expect_error("ppo:\n  clip: 5\n", {"ppo.clip", "out of range", "5"});
  expect_error("variant: turbo\n", {"variant", "turbo", "no-tcg"});
  expect_error("command:\n  vx: [1, -1]\n", {"command.vx", "min > max"});
  expect_error("env:\n  terrains: [flat, ice]\n", {"env.terrains", "ice"});
  expect_error("policy:\n  actor_hidden: []\n", {"policy.actor_hidden", "empty"});
  expect_error("run:\n  iterations: -3\n", {"run.iterations", "-3"});
}

TEST(TrainerConfig, OverridesAndRoundTrip) {
  TrainConfig c;
  apply_override(c, "ppo.lr=5e-4");
  apply_override(c, "amp.disc_hidden=[128, 64]");
  apply_override(c, "variant=no-tpp");
  apply_override(c, "env.clips_path=/tmp/x y");
  EXPECT_DOUBLE_EQ(c.ppo.lr, 5e-4);
  EXPECT_EQ(c.amp.disc_hidden, (std::vector<int>{128, 64}));
  EXPECT_THROW(apply_override(c, "nokey=1"), std::runtime_error);
  EXPECT_THROW(apply_override(c, "ppo.lr"), std::runtime_error);
  const auto back = parse_config(to_yaml(c), "roundtrip");
  EXPECT_EQ(to_yaml(back), to_yaml(c));
  EXPECT_EQ(back.variant, Variant::kNoTpp);
  EXPECT_EQ(back.env.clips_path, "/tmp/x y");
}

TEST(TrainerConfig, ShippedConfigsParse) {
  for (const char* name : {"main_job.yaml", "full.yaml", "no_tcg.yaml", "no_tpp.yaml", "single_scale.yaml",
                           "hard_gated.yaml"}) {
    const std::string p = std::string(UNIRELO_SOURCE_DIR) + "/examples/configs/" + name;
    EXPECT_NO_THROW((void)load_config(p)) << p;
  }
}

TEST(TrainerGae, MatchesBruteForceSums) {
  const int T = 7, N = 3;
  std::mt19937 g(3);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> r(T * N), v(T * N), last(N);
  std::vector<std::uint8_t> d(T * N, 0);
  for (auto& x : r) x = u(g);
  for (auto& x : v) x = u(g);
  for (auto& x : last) x = u(g);
  d[2 * N + 1] = 1;  // env 1 ends after step 2
  d[5 * N + 2] = 1;
  const double gamma = 0.97, lam = 0.9;
  std::vector<float> adv, ret;
  compute_gae(r, v, d, last, T, N, gamma, lam, adv, ret);
  // brute force: A_t = Σ_k (γλ)^k δ_{t+k} until (and including) the terminal step
  for (int e = 0; e < N; ++e)
    for (int t = 0; t < T; ++t) {
      double a = 0, w = 1;
      for (int k = t; k < T; ++k) {
        const bool done = d[k * N + e];
        const double vnext = k + 1 < T ? v[(k + 1) * N + e] : last[e];
        const double delta = r[k * N + e] + (done ? 0.0 : gamma * vnext) - v[k * N + e];
        a += w * delta;
        if (done) break;
        w *= gamma * lam;
      }
      EXPECT_NEAR(adv[t * N + e], a, 1e-5);
      EXPECT_NEAR(ret[t * N + e], a + v[t * N + e], 1e-5);
    }
}

TEST(TrainerNorm, WelfordMatchesTwoPass) {
  std::mt19937 g(5);
  std::normal_distribution<float> n(3, 2);
  const int D = 4;
  RunningNorm rn(D);
  std::vector<float> all;
  for (int b = 0; b < 5; ++b) {
    std::vector<float> x(static_cast<std::size_t>((b + 1) * 7 * D));
    for (auto& v : x) v = n(g);
    rn.update(x.data(), (b + 1) * 7);
    all.insert(all.end(), x.begin(), x.end());
  }
  const int M = static_cast<int>(all.size()) / D;
  for (int i = 0; i < D; ++i) {
    double m = 0, s = 0;
    for (int k = 0; k < M; ++k) m += all[k * D + i];
    m /= M;
    for (int k = 0; k < M; ++k) s += (all[k * D + i] - m) * (all[k * D + i] - m);
    EXPECT_NEAR(rn.mean(i), m, 1e-9);
    EXPECT_NEAR(rn.var(i), s / M, 1e-9);
  }
  std::vector<float> y{1.f, 2.f, 3.f, 1e9f};
  rn.normalize(y.data(), 1);
  EXPECT_NEAR(y[0], (1.0 - rn.mean(0)) / (rn.stddev(0) + RunningNorm::kEps), 1e-5);
  EXPECT_FLOAT_EQ(y[3], static_cast<float>(RunningNorm::kClip));
}

TEST(TrainerReplay, FifoAndSampling) {
  ReplayBuffer rb(3, 2);
  const float w[4][2] = {{1, 1}, {2, 2}, {3, 3}, {4, 4}};
  for (int i = 0; i < 4; ++i) rb.push(w[i], 0.1f * i);
  EXPECT_EQ(rb.size(), 3);
  // slot 0 was overwritten by the 4th window
  EXPECT_FLOAT_EQ(rb.window(0)[0], 4.f);
  EXPECT_FLOAT_EQ(rb.alpha(0), 0.3f);
  Rng rng(1);
  std::vector<int> idx;
  rb.sample_indices(rng, 1000, idx);
  int hist[3] = {0, 0, 0};
  for (int i : idx) {
    ASSERT_GE(i, 0);
    ASSERT_LT(i, 3);
    ++hist[i];
  }
  for (int h : hist) EXPECT_GT(h, 250);
  ByteWriter bw;
  rb.save(bw);
  ReplayBuffer other(3, 2);
  ByteReader br(bw.bytes(), "replay");
  other.load(br);
  EXPECT_FLOAT_EQ(other.window(1)[1], 2.f);
  ReplayBuffer wrong(4, 2);
  ByteReader br2(bw.bytes(), "replay");
  EXPECT_THROW(wrong.load(br2), std::runtime_error);
}

TEST(TrainerRng, NormalMoments) {
  Rng rng(9);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = rng_normal(rng);
    s += z;
    s2 += z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
}

TEST(TrainerCheckpoint, RoundTripAndDamage) {
  const std::string dir = tmp_dir();
  const std::string path = dir + "/c.bin";
  Sections s{{"a", "hello"}, {"b", std::string(1000, 'x')}};
  write_checkpoint_file(path, s);
  EXPECT_EQ(read_checkpoint_file(path), s);
  const auto size = std::filesystem::file_size(path);
  // truncated
  std::filesystem::copy_file(path, dir + "/t.bin", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(dir + "/t.bin", size - 10);
  try {
    (void)read_checkpoint_file(dir + "/t.bin");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("t.bin"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
  // one flipped byte
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('Z');
  }
  try {
    (void)read_checkpoint_file(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  // foreign file
  std::ofstream(dir + "/f.bin") << "hello world, not a checkpoint";
  EXPECT_THROW((void)read_checkpoint_file(dir + "/f.bin"), std::runtime_error);
  EXPECT_THROW((void)read_checkpoint_file(dir + "/missing.bin"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(TrainerCheckpoint, FailedWriteKeepsPrevious) {
  const std::string dir = tmp_dir();
  const std::string path = dir + "/c.bin";
  Sections s{{"a", "first"}};
  write_checkpoint_file(path, s);
  // make the directory read-only: the temp file cannot be created, the old file must survive
  std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const bool can_still_write = ::access(dir.c_str(), W_OK) == 0;  // root ignores permissions
  if (!can_still_write) {
    EXPECT_THROW(write_checkpoint_file(path, Sections{{"a", "second"}}), std::runtime_error);
  }
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
  EXPECT_EQ(read_checkpoint_file(path).at("a"), "first");
  // a rename onto a directory fails after the temp file was written: old content intact, no temp left
  std::filesystem::create_directories(dir + "/d.bin");
  std::ofstream(dir + "/d.bin/keep") << "x";
  EXPECT_THROW(write_checkpoint_file(dir + "/d.bin", Sections{{"a", "z"}}), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(dir + "/d.bin/keep"));
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

}  // namespace
