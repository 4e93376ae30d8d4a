// core_test.cpp — torch-free pieces: config parsing/validation, GAE, running normalizer, replay
// buffer, checkpoint container (truncation, corruption, atomic replacement).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "trainer/checkpoint.hpp"
#include "trainer/cli_checks.hpp"
#include "trainer/config.hpp"
#include "trainer/rl_core.hpp"
#include "test_support.hpp"

namespace {

using namespace trainer;
using test::error_of;

/// A fresh directory of its own per call (mkdtemp), so concurrent test runs never share files.
std::string tmp_dir() { return test::fresh_dir("unirelo_core_test"); }


std::string slurp_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

/// A container around `payload` with a correct header and checksum (what write_checkpoint_file writes).
std::string container(const std::string& payload, std::uint64_t announced) {
  ByteWriter w;
  for (char c : std::string("UNIRELOC")) w.pod(c);
  w.pod<std::uint32_t>(kCheckpointVersion);
  w.pod<std::uint64_t>(announced);
  std::string out = w.take() + payload;
  const std::uint64_t sum = fnv1a64(payload.data(), payload.size());
  out.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return out;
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
  expect_error("amp:\n  masked_joints: [waist_roll, waist_roll]\n", {"amp.masked_joints", "'waist_roll' is listed twice"});
  expect_error("amp:\n  masked_joints: waist_roll\n", {"amp.masked_joints", "expected a list"});
}

TEST(TrainerConfig, MaskedJointsParseAndRoundTrip) {
  const TrainConfig c = parse_config("amp:\n  masked_joints: [left_wrist_roll, key.head.z]\n", "m.yaml");
  EXPECT_EQ(c.amp.masked_joints, (std::vector<std::string>{"left_wrist_roll", "key.head.z"}));
  EXPECT_EQ(parse_config(to_yaml(c), "again.yaml").amp.masked_joints, c.amp.masked_joints);
  EXPECT_TRUE(parse_config("variant: full\n", "d.yaml").amp.masked_joints.empty());  // the paper's: all features
}

TEST(TrainerConfig, PoseListsAreEmptyOrExactlyTheirLengthOfAnglesAndRoundTrip) {
  const TrainConfig d = parse_config("variant: full\n", "d.yaml");
  EXPECT_TRUE(d.reward.upper_pose.empty());  // the default pose
  EXPECT_TRUE(d.reward.gait_stance_pose.empty());
  const TrainConfig c = parse_config("reward:\n  gait_stance_pose: [-0.37, 0.87, -0.52]\n  upper_pose: [0, 0, 0, 0.2, 0.2, 0, 1.2, 0, 0, 0, "
                                     "0.2, -0.2, 0, 1.2, 0, 0, 0]\n",
                                     "p.yaml");
  EXPECT_EQ(c.reward.gait_stance_pose, (std::vector<double>{-0.37, 0.87, -0.52}));
  ASSERT_EQ(c.reward.upper_pose.size(), 17u);
  EXPECT_EQ(c.reward.upper_pose[6], 1.2);
  EXPECT_EQ(c.reward.upper_pose[11], -0.2);
  const TrainConfig again = parse_config(to_yaml(c), "again.yaml");
  EXPECT_EQ(again.reward.gait_stance_pose, c.reward.gait_stance_pose);
  EXPECT_EQ(again.reward.upper_pose, c.reward.upper_pose);
  expect_error("reward:\n  gait_stance_pose: [0.1, 0.2]\n", {"bad.yaml", "reward.gait_stance_pose", "list of 3 angles"});
  expect_error("reward:\n  gait_stance_pose: 0.3\n", {"reward.gait_stance_pose", "expected [] or a list of 3"});
  expect_error("reward:\n  gait_stance_pose: [0.1, knee, 0.2]\n", {"reward.gait_stance_pose", "entry 1", "knee"});
  expect_error("reward:\n  gait_stance_pose: [0.1, .nan, 0.2]\n", {"reward.gait_stance_pose", "entry 1", "not finite"});
  expect_error("reward:\n  upper_pose: [0, 0, 0, 0, 0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
               {"reward.upper_pose", "entry 6 (9) out of range"});
  expect_error("reward:\n  upper_pose: [0, 0, 0]\n", {"reward.upper_pose", "list of 17 angles"});
}

// The method's open numbers (Eqs. 8-10) are keys like any other: nested or dotted, round-tripped by
// to_yaml, and a bad value is refused with the key, the entry and the value.
TEST(TrainerConfig, MethodKeysParseRoundTripAndRefuseBadValues) {
  const TrainConfig c = parse_config("method:\n  w_c: 0.1\n  beta: [10, 2, 1, 5, 2, 0]\nmethod.e_norm: 3\n", "m.yaml");
  EXPECT_EQ(c.method.w_c, 0.1);
  EXPECT_EQ(c.method.beta[5], 0.0);
  EXPECT_EQ(c.method.beta[0], 10.0);
  EXPECT_EQ(c.method.e_norm, 3.0);
  EXPECT_EQ(c.method.w_m, TrainConfig{}.method.w_m);  // unset keys keep their defaults
  const TrainConfig again = parse_config(to_yaml(c), "again.yaml");
  EXPECT_EQ(to_yaml(again), to_yaml(c));
  EXPECT_EQ(again.method.beta, c.method.beta);
  expect_error("method:\n  w_c: -0.1\n", {"bad.yaml", "method.w_c", "out of range", "-0.1"});
  expect_error("method:\n  beta: [1, 2, 3]\n", {"method.beta", "list of 6 values", "margin, knee"});
  expect_error("method:\n  beta: [1, 2, 3, 4, 5, -6]\n", {"method.beta", "entry 5 (-6) out of range"});
  expect_error("method:\n  beta: [1, 2, x, 4, 5, 6]\n", {"method.beta", "entry 2"});
  expect_error("method:\n  e_tol: 5\n", {"bad.yaml", "method.e_norm", "must exceed method.e_tol", "5"});
  expect_error("method:\n  w_q: 1\n", {"method.w_q", "unknown key"});
}

TEST(TrainerConfig, OverridesAndRoundTrip) {
  TrainConfig c;
  apply_override(c, "ppo.lr=5e-4");
  apply_override(c, "amp.disc_hidden=[128, 64]");
  apply_override(c, "variant=no-tpp");
  apply_override(c, "env.clips_path=/tmp/x y");
  EXPECT_TRUE(c.env.pushes);  // the randomization's default
  apply_override(c, "env.pushes=false");
  apply_override(c, "reward.rise_form=product");
  apply_override(c, "start.below_floor=0.25");
  EXPECT_THROW(apply_override(c, "reward.rise_form=max"), std::runtime_error);
  EXPECT_THROW(apply_override(c, "start.below_floor=1.5"), std::runtime_error);
  EXPECT_DOUBLE_EQ(c.ppo.lr, 5e-4);
  EXPECT_EQ(c.amp.disc_hidden, (std::vector<int>{128, 64}));
  EXPECT_THROW(apply_override(c, "nokey=1"), std::runtime_error);
  EXPECT_THROW(apply_override(c, "ppo.lr"), std::runtime_error);
  const auto back = parse_config(to_yaml(c), "roundtrip");
  EXPECT_EQ(to_yaml(back), to_yaml(c));
  EXPECT_EQ(back.variant, Variant::kNoTpp);
  EXPECT_EQ(back.env.clips_path, "/tmp/x y");
  EXPECT_FALSE(back.env.pushes);
  EXPECT_EQ(back.reward.rise_form, "product");
  EXPECT_DOUBLE_EQ(back.start.below_floor, 0.25);
}

// One engine name set with the evaluator (--sim bullet|mujoco, g1sim::physics_from_name): "bullet" is
// the default and the name a config is saved with; "g1", the former name, still reads (as "bullet").
TEST(TrainerConfig, BackendNamesAreTheEngineNamesWithG1AsAnAlias) {
  EXPECT_EQ(TrainConfig{}.env.backend, "bullet");
  EXPECT_EQ(parse_config("env:\n  backend: bullet\n", "b.yaml").env.backend, "bullet");
  EXPECT_EQ(parse_config("env:\n  backend: mujoco\n", "m.yaml").env.backend, "mujoco");
  EXPECT_EQ(parse_config("env:\n  backend: fake\n", "f.yaml").env.backend, "fake");
  const TrainConfig old = parse_config("env:\n  backend: g1\n", "old.yaml");
  EXPECT_EQ(old.env.backend, "bullet");
  EXPECT_NE(to_yaml(old).find("env.backend: \"bullet\""), std::string::npos);
  TrainConfig c;
  apply_override(c, "env.backend=g1");
  EXPECT_EQ(c.env.backend, "bullet");
  expect_error("env:\n  backend: physx\n", {"env.backend", "physx", "bullet", "mujoco"});
  // A shipped run's saved config says "g1" (written before the rename): it loads as bullet.
  const std::string saved = std::string(UNIRELO_SOURCE_DIR) + "/examples/policies/g1_getup_flat/run/config.yaml";
  EXPECT_EQ(load_config(saved).env.backend, "bullet");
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
  // the temp file cannot be created (a directory holds its name; this fails for root too): the
  // write throws naming the temp file and the old file survives
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::filesystem::create_directories(tmp);
  const std::string err = error_of([&] { write_checkpoint_file(path, Sections{{"a", "second"}}); });
  EXPECT_EQ(err.rfind("checkpoint " + path + ": cannot create temp file " + tmp + ": ", 0), 0u) << err;
  std::filesystem::remove(tmp);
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

// --- hostile inputs: every class of the hardening issue, asserting the exact message ---

TEST(TrainerCheckpoint, LengthsAreCheckedAgainstTheFileBeforeUse) {
  const std::string dir = tmp_dir();
  // 20..27 bytes: a header but no room for the checksum (the arithmetic once wrapped here)
  for (std::size_t n = 20; n < 28; ++n) {
    const std::string p = write_bytes(dir + "/short.bin", container("", 0).substr(0, n));
    EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(p); }),
              "checkpoint " + p + ": truncated (" + std::to_string(n) + " bytes, header and checksum need 28)");
  }
  // a length that wraps kHead + len + 8 to the real file size
  const std::string wrap = write_bytes(dir + "/wrap.bin", container("", std::uint64_t(0) - 8));
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(wrap); }),
            "checkpoint " + wrap + ": truncated or padded: header announces 18446744073709551608 payload bytes, "
            "file holds 0");
  // valid checksum, hostile section table: a huge count, a huge name length, a duplicate section
  ByteWriter huge_count;
  huge_count.pod<std::uint64_t>(std::uint64_t(1) << 60);
  const std::string hc = huge_count.take();
  const std::string p1 = write_bytes(dir + "/count.bin", container(hc, hc.size()));
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(p1); }),
            "checkpoint " + p1 + ": malformed (section count 1152921504606846976 at byte 8)");
  ByteWriter huge_name;
  huge_name.pod<std::uint64_t>(1);
  huge_name.pod<std::uint64_t>(std::uint64_t(0) - 1);
  huge_name.pod<std::uint64_t>(0);
  const std::string hn = huge_name.take();
  const std::string p2 = write_bytes(dir + "/name.bin", container(hn, hn.size()));
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(p2); }),
            "checkpoint " + p2 + ": malformed (string length 18446744073709551615 exceeds the 8 bytes left at byte 16)");
  ByteWriter dup;
  dup.pod<std::uint64_t>(2);
  for (int i = 0; i < 2; ++i) {
    dup.str("a");
    dup.str("x");
  }
  const std::string dp = dup.take();
  const std::string p3 = write_bytes(dir + "/dup.bin", container(dp, dp.size()));
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(p3); }),
            "checkpoint " + p3 + ": malformed (duplicate section 'a' at byte 35)");
  // not a regular file: a directory, a device that never ends
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(dir); }), "checkpoint " + dir + ": not a regular file");
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file("/dev/zero"); }), "checkpoint /dev/zero: not a regular file");
  std::filesystem::remove_all(dir);
}

TEST(TrainerCheckpoint, VectorLengthCannotWrapTheSizeCheck) {
  ByteWriter w;
  w.pod<std::uint64_t>(std::uint64_t(1) << 61);  // × sizeof(double) wraps to 0 in 64 bits
  const std::string b = w.take();
  ByteReader r(b, "section 'x'");
  EXPECT_EQ(error_of([&] { (void)r.vec<double>(std::uint64_t(1) << 62); }),
            "section 'x': malformed (vector length 2305843009213693952 exceeds the limit 4611686018427387904 or the 0 "
            "bytes left at byte 8)");
}

TEST(TrainerCheckpoint, NormalizerAndReplayValuesAreRangeChecked) {
  auto norm_bytes = [](double count, double mean, double m2) {
    ByteWriter w;
    w.pod(count);
    w.vec(std::vector<double>{0.0, mean});
    w.vec(std::vector<double>{1.0, m2});
    return w.take();
  };
  auto load_norm = [](const std::string& b) {
    ByteReader r(b, "checkpoint c.bin section 'obs_norm'");
    RunningNorm n(2);
    n.load(r, 2);
  };
  EXPECT_EQ(error_of([&] { load_norm(norm_bytes(10, std::nan(""), 1)); }),
            "checkpoint c.bin section 'obs_norm': malformed (normalizer entry 1 not finite (mean nan, m2 1.000000) at byte 56)");
  EXPECT_EQ(error_of([&] { load_norm(norm_bytes(-3, 0, 1)); }),
            "checkpoint c.bin section 'obs_norm': malformed (normalizer count -3.000000 is neither 0 nor a finite count >= 1 "
            "at byte 56)");
  EXPECT_EQ(error_of([&] { load_norm(norm_bytes(10, 0, -1)); }),
            "checkpoint c.bin section 'obs_norm': malformed (normalizer entry 1 not finite (mean 0.000000, m2 -1.000000) at byte 56)");
  EXPECT_EQ(error_of([&] { load_norm(norm_bytes(10, 0.5, 2)); }), "(no error)");

  ReplayBuffer rb(2, 2);
  const float w0[2] = {1.f, std::nanf("")};
  rb.push(w0, 0.5f);
  ByteWriter bw;
  rb.save(bw);
  ReplayBuffer other(2, 2);
  ByteReader br(bw.bytes(), "replay");
  EXPECT_EQ(error_of([&] { other.load(br); }), "replay: malformed (replay window 0 holds a non-finite value at byte 56)");
}

TEST(TrainerCheckpoint, StaleTemporariesOfDeadWritersAreRemoved) {
  const std::string dir = tmp_dir();
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // reaped: this pid runs nothing now
  const std::string pid = std::to_string(child);
  const std::string dead = dir + "/checkpoint.bin.tmp." + pid;
  const std::string dead_empty = dir + "/checkpoint.optimizer.bin.tmp." + pid;  // killed right after open
  const std::string mine = dir + "/checkpoint.bin.tmp." + std::to_string(::getpid());
  const std::string other = dir + "/notes.tmp.txt";
  const std::string user_tmp = dir + "/notes.tmp." + pid;          // a user's file in the writer's pid style
  const std::string user_bin = dir + "/data.bin.tmp." + pid;       // the writer's name, not its bytes
  for (const auto& p : {dead, mine}) std::ofstream(p) << "UNIRELOC\x01";
  std::ofstream{dead_empty};
  for (const auto& p : {other, user_tmp, user_bin}) std::ofstream(p) << "x";
  auto removed = remove_stale_checkpoint_temps(dir);
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{dead, dead_empty}));
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(mine));      // a live writer's temp is kept
  EXPECT_TRUE(std::filesystem::exists(other));     // not a writer's temp
  EXPECT_TRUE(std::filesystem::exists(user_tmp));  // *.tmp.<digits> is not enough
  EXPECT_TRUE(std::filesystem::exists(user_bin));  // nor the name without the checkpoint magic
  std::filesystem::remove_all(dir);
}

TEST(TrainerConfig, FileMustBeOneNonEmptyMappingFromARegularFile) {
  const std::string dir = tmp_dir();
  const std::string empty = write_bytes(dir + "/empty.yaml", "");
  const std::string comments = write_bytes(dir + "/comments.yaml", "# only a comment\n\n   # another\n");
  EXPECT_EQ(error_of([&] { (void)load_config(empty); }),
            empty + ": empty config (no keys; a config is a non-empty mapping)");
  EXPECT_EQ(error_of([&] { (void)load_config(comments); }),
            comments + ": empty config (no keys; a config is a non-empty mapping)");
  EXPECT_EQ(error_of([&] { (void)load_config("/dev/null"); }), "config /dev/null: not a regular file");
  EXPECT_EQ(error_of([&] { (void)load_config(dir); }), "config " + dir + ": not a regular file");
  EXPECT_EQ(error_of([&] { (void)load_config(dir + "/missing.yaml"); }).rfind("config " + dir + "/missing.yaml: cannot open", 0), 0u);
  const std::string two = write_bytes(dir + "/two.yaml", "ppo:\n  lr: 1.0e-4\n---\nppo:\n  lr: 0.5\n");
  EXPECT_EQ(error_of([&] { (void)load_config(two); }), two + ":3: a second YAML document (a config is one document)");
  EXPECT_EQ(error_of([&] { (void)parse_config("- 1\n- 2\n", "list.yaml"); }),
            "list.yaml:1: top level must be a non-empty mapping (value '[1, 2]')");
  EXPECT_EQ(error_of([&] { (void)parse_config("ppo: {}\n", "m.yaml"); }), "m.yaml:1: key 'ppo': empty mapping (value '{}')");
  std::filesystem::remove_all(dir);
}

TEST(TrainerConfig, DuplicateKeysAreErrorsWithBothLines) {
  EXPECT_EQ(error_of([&] { (void)parse_config("ppo:\n  lr: 1.0e-4\n  epochs: 2\n  lr: 0.5\n", "d.yaml"); }),
            "d.yaml:4: key 'ppo.lr' given twice (first at line 2; value '0.5')");
  // the same key in its nested and its dotted spelling
  EXPECT_EQ(error_of([&] { (void)parse_config("ppo:\n  lr: 1.0e-4\nppo.lr: 2.0e-4\n", "d.yaml"); }),
            "d.yaml:3: key 'ppo.lr' given twice (first at line 2; value '2.0e-4')");
  EXPECT_EQ(error_of([&] { (void)parse_config("ppo:\n  lr: 1.0e-4\nppo:\n  clip: 0.1\n", "d.yaml"); }),
            "(no error)");  // a section may be split; only a leaf key counts twice
}

TEST(TrainerConfig, ErrorsCarryTheLine) {
  EXPECT_EQ(error_of([&] { (void)parse_config("run:\n  seed: 3\n  iterations: -3\n", "bad.yaml"); }),
            "bad.yaml:3: key 'run.iterations': out of range [0, 100000000] (value '-3')");
  EXPECT_EQ(error_of([&] { (void)parse_config("ppo:\n  lr: .nan\n", "bad.yaml"); }),
            "bad.yaml:2: key 'ppo.lr': not finite (value '.nan')");
  EXPECT_EQ(error_of([&] { (void)parse_config("ppo:\n  lr: [1\n", "bad.yaml"); }).rfind("bad.yaml:", 0), 0u);
}

}  // namespace

TEST(TrainerCheckpoint, NewFilesUseTheStandardFnvBasisAndOlderOnesStillLoad) {
  const std::string dir = tmp_dir();
  // the standard FNV-1a 64 offset basis: what standard tools compute ("a" -> af63dc4c8601ec8c)
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(kFnv1a64Basis, 14695981039346656037ull);
  write_checkpoint_file(dir + "/new.bin", {{"x", "payload"}});
  const std::string bytes = slurp_file(dir + "/new.bin");
  const std::string body = bytes.substr(20, bytes.size() - 28);
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  EXPECT_EQ(stored, fnv1a64(body.data(), body.size(), 14695981039346656037ull));
  // a file checksummed with the older basis (1469598103934665603) still reads
  std::string old = bytes.substr(0, bytes.size() - 8);
  const std::uint64_t legacy = fnv1a64(body.data(), body.size(), kFnv1a64LegacyBasis);
  old.append(reinterpret_cast<const char*>(&legacy), 8);
  write_bytes(dir + "/old.bin", old);
  EXPECT_EQ(read_checkpoint_file(dir + "/old.bin").at("x"), "payload");
  // and the shipped checkpoint, written before the change
  const std::string shipped = std::string(UNIRELO_SOURCE_DIR) + "/examples/policies/g1_getup_flat/run/checkpoint.bin";
  EXPECT_EQ(read_checkpoint_file(shipped).count("actor_critic"), 1u);
  // any other checksum is still damage
  std::string bad = bytes;
  bad[bad.size() - 1] ^= 1;
  write_bytes(dir + "/bad.bin", bad);
  EXPECT_EQ(error_of([&] { (void)read_checkpoint_file(dir + "/bad.bin"); }),
            "checkpoint " + dir + "/bad.bin: corrupt (checksum mismatch)");
  std::filesystem::remove_all(dir);
}

TEST(TrainerCli, RepeatedSetKeysAreRefusedNamingBoth) {
  EXPECT_EQ(error_of([] { refuse_repeated_overrides({"ppo.lr=1e-4", "run.seed=2", "ppo.lr=2e-4"}); }),
            "--set ppo.lr is given twice (ppo.lr=1e-4 and ppo.lr=2e-4); give each key once");
  EXPECT_EQ(error_of([] { refuse_repeated_overrides({"ppo.lr=1e-4", "run.seed=2"}); }), "(no error)");
}
