// onnx_test.cpp — the ONNX export: the file a trained-format actor becomes is accepted by ONNX's
// checker, carries the fixed names and shapes of the sidecar, and gives the same actions in a real
// runtime (ONNX Runtime via node) as the TorchScript export and as a direct evaluation of the
// weights: on the fake trainer's checkpoint and on an actor of the G1's real sizes (480 → 29).
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "onnx_actor/onnx_actor.hpp"
#include "trainer/app.hpp"
#include "trainer/trainer.hpp"
#include "test_support.hpp"

extern char** environ;

namespace {

using namespace trainer;
using namespace onnx_actor;

std::string test_dir(const std::string& name) { return test::fresh_dir("unirelo_onnx_test_" + name); }

// ONNX Runtime: node + the onnxruntime-node package the build installed (npm ci of tests/onnx).
bool have_runtime() {
  return std::filesystem::exists(UNIRELO_NODE) &&
         std::filesystem::exists(std::string(UNIRELO_ONNX_NODE_MODULES) + "/onnxruntime-node/package.json");
}

int run_node(const std::string& model, const std::string& case_json) {
  const std::string script = std::string(UNIRELO_SOURCE_DIR) + "/examples/trainer/tests/onnx/onnx_parity.mjs";
  std::vector<std::string> args{UNIRELO_NODE, script, model, case_json};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // the script resolves onnxruntime-node from NODE_PATH (the build tree's node_modules)
  std::vector<std::string> env{std::string("NODE_PATH=") + UNIRELO_ONNX_NODE_MODULES};
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("NODE_PATH=", 0) != 0) env.emplace_back(*e);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), envp.data()) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void write_case(const std::string& path, int O, int A, int N, const std::vector<float>& obs, const std::vector<float>& expect,
                double tol) {
  nlohmann::json j;
  j["obs_dim"] = O;
  j["action_dim"] = A;
  j["batch"] = N;
  j["obs"] = obs;
  j["expected"] = expect;
  j["tolerance"] = tol;
  std::ofstream(path) << j.dump();
}

// The actor evaluated directly from its weights, in double precision.
std::vector<float> reference(const ActorWeights& a, const std::vector<float>& obs, int N) {
  std::vector<float> out;
  for (int n = 0; n < N; ++n) {
    std::vector<double> x(static_cast<std::size_t>(a.obs_dim));
    for (int i = 0; i < a.obs_dim; ++i) {
      const double z = (obs[static_cast<std::size_t>(n * a.obs_dim + i)] - a.obs_mean[static_cast<std::size_t>(i)]) /
                       a.obs_denom[static_cast<std::size_t>(i)];
      x[static_cast<std::size_t>(i)] = std::min(a.obs_clip, std::max(-a.obs_clip, z));
    }
    for (std::size_t l = 0; l < a.layers.size(); ++l) {
      const auto& L = a.layers[l];
      std::vector<double> y(static_cast<std::size_t>(L.out));
      for (int o = 0; o < L.out; ++o) {
        double s = L.b[static_cast<std::size_t>(o)];
        for (int i = 0; i < L.in; ++i) s += double(L.W[static_cast<std::size_t>(o * L.in + i)]) * x[static_cast<std::size_t>(i)];
        y[static_cast<std::size_t>(o)] = (l + 1 < a.layers.size() && s < 0) ? std::expm1(s) : s;
      }
      x = y;
    }
    for (double v : x) out.push_back(static_cast<float>(v));
  }
  return out;
}

/// Appends dense layers a.obs_dim → widths... to `a` with N(0, 1) draws: weights divided by
/// √fan_in when `fan_in_scaled` (activations of a real-sized net stay O(1)), biases times b_scale.
void add_random_layers(ActorWeights& a, std::initializer_list<int> widths, std::mt19937& rng, bool fan_in_scaled,
                       float b_scale) {
  std::normal_distribution<float> g(0.f, 1.f);
  int prev = a.obs_dim;
  for (int out : widths) {
    ActorWeights::Layer L{out, prev, {}, {}};
    const float w_scale = fan_in_scaled ? 1.f / std::sqrt(static_cast<float>(prev)) : 1.f;
    for (int k = 0; k < out * prev; ++k) L.W.push_back(w_scale * g(rng));
    for (int k = 0; k < out; ++k) L.b.push_back(b_scale * g(rng));
    a.layers.push_back(L);
    prev = out;
  }
}

TEST(OnnxExport, RealSizedActorMatchesItsWeightsInOnnxRuntime) {
  if (!onnx_export_available()) GTEST_SKIP() << "built without libonnx-dev";
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.f, 1.f);
  ActorWeights a;
  a.obs_dim = 480;
  a.action_dim = 29;
  add_random_layers(a, {256, 128, 29}, rng, true, 0.1f);
  for (int i = 0; i < 480; ++i) {
    a.obs_mean.push_back(0.3f * g(rng));
    a.obs_denom.push_back(0.5f + std::abs(g(rng)));
  }
  a.obs_clip = 5.0;
  const std::string dir = test_dir("real");
  write_onnx_actor(a, dir + "/policy.onnx");
  ASSERT_TRUE(std::filesystem::exists(dir + "/policy.onnx"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/policy.onnx.tmp"));
  const int N = 16;
  std::vector<float> obs;
  for (int k = 0; k < N * 480; ++k) obs.push_back(3.f * g(rng));  // some beyond the clip
  write_case(dir + "/case.json", 480, 29, N, obs, reference(a, obs, N), 1e-5);
  if (!have_runtime()) GTEST_SKIP() << "ONNX Runtime not installed (node + onnxruntime-node: npm ci in tests/onnx)";
  EXPECT_EQ(run_node(dir + "/policy.onnx", dir + "/case.json"), 0);
  // the comparison can fail: a perturbed expectation is rejected
  auto bad = reference(a, obs, N);
  bad[5] += 1e-3f;
  write_case(dir + "/bad.json", 480, 29, N, obs, bad, 1e-5);
  EXPECT_EQ(run_node(dir + "/policy.onnx", dir + "/bad.json"), 1);
}

TEST(OnnxExport, ExportWritesOnnxThatMatchesTorchScript) {
  if (!onnx_export_available()) GTEST_SKIP() << "built without libonnx-dev";
  TrainConfig c = test::tiny_config();
  c.ppo.epochs = 1;
  c.ppo.minibatches = 1;
  auto t = make_trainer(c);
  (void)t->run_iteration();  // trained-format weights and a non-trivial normalizer
  const std::string dir = test_dir("export");
  t->save_checkpoint(dir + "/ck.bin");
  export_policy(dir + "/ck.bin", dir + "/out");
  ASSERT_TRUE(std::filesystem::exists(dir + "/out/policy.onnx"));
  std::ifstream js(dir + "/out/policy.json");
  const auto meta = nlohmann::json::parse(js);
  EXPECT_EQ(meta.at("onnx_file"), "policy.onnx");
  EXPECT_EQ(meta.at("onnx_opset"), kOnnxOpset);
  EXPECT_EQ(meta.at("onnx_input").at("name"), kOnnxInput);
  EXPECT_EQ(meta.at("onnx_output").at("name"), kOnnxOutput);
  const int O = meta.at("obs_dim"), A = meta.at("action_dim");
  EXPECT_EQ(meta.at("onnx_input").at("shape").at(1), O);
  EXPECT_EQ(meta.at("onnx_output").at("shape").at(1), A);
  std::mt19937 rng(11);
  std::normal_distribution<float> g(0.f, 2.f);
  const int N = 8;
  std::vector<float> obs, expect;
  for (int n = 0; n < N; ++n) {
    std::vector<float> o;
    for (int i = 0; i < O; ++i) o.push_back(g(rng));
    const auto act = run_exported_policy(dir + "/out/policy.pt", o);
    ASSERT_EQ(static_cast<int>(act.size()), A);
    obs.insert(obs.end(), o.begin(), o.end());
    expect.insert(expect.end(), act.begin(), act.end());
  }
  write_case(dir + "/case.json", O, A, N, obs, expect, 1e-5);
  if (!have_runtime()) GTEST_SKIP() << "ONNX Runtime not installed (node + onnxruntime-node: npm ci in tests/onnx)";
  EXPECT_EQ(run_node(dir + "/out/policy.onnx", dir + "/case.json"), 0);
}

TEST(OnnxExport, ReadBackGivesTheWeightsBitForBit) {
  if (!onnx_export_available()) GTEST_SKIP() << "built without libonnx-dev";
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 1.f);
  ActorWeights a;
  a.obs_dim = 7;
  a.action_dim = 3;
  a.obs_clip = 4.5;
  for (int i = 0; i < 7; ++i) a.obs_mean.push_back(g(rng)), a.obs_denom.push_back(1.f + std::abs(g(rng)));
  add_random_layers(a, {5, 4, 3}, rng, false, 1.f);
  const std::string dir = test_dir("readback");
  write_onnx_actor(a, dir + "/p.onnx");
  const ActorWeights b = read_onnx_actor(dir + "/p.onnx");
  EXPECT_EQ(b.obs_dim, 7);
  EXPECT_EQ(b.action_dim, 3);
  EXPECT_EQ(b.obs_clip, 4.5);
  EXPECT_EQ(b.obs_mean, a.obs_mean);
  EXPECT_EQ(b.obs_denom, a.obs_denom);
  ASSERT_EQ(b.layers.size(), a.layers.size());
  for (std::size_t l = 0; l < a.layers.size(); ++l) {
    EXPECT_EQ(b.layers[l].W, a.layers[l].W) << l;
    EXPECT_EQ(b.layers[l].b, a.layers[l].b) << l;
    EXPECT_EQ(b.layers[l].in, a.layers[l].in) << l;
  }
  std::ofstream(dir + "/junk.onnx") << "not a protobuf at all \x01\x02";
  try {
    (void)read_onnx_actor(dir + "/junk.onnx");
    FAIL() << "read a junk file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.onnx"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_onnx_actor(dir + "/absent.onnx"), std::runtime_error);
}

TEST(OnnxExport, InconsistentActorIsRejectedWithTheLayer) {
  if (!onnx_export_available()) GTEST_SKIP() << "built without libonnx-dev";
  ActorWeights a;
  a.obs_dim = 3;
  a.action_dim = 2;
  a.obs_mean = {0, 0, 0};
  a.obs_denom = {1, 1, 1};
  a.obs_clip = 5;
  a.layers.push_back({4, 3, std::vector<float>(12, 0.f), std::vector<float>(4, 0.f)});
  a.layers.push_back({2, 5, std::vector<float>(10, 0.f), std::vector<float>(2, 0.f)});  // expects 4 inputs
  const std::string dir = test_dir("bad");
  try {
    write_onnx_actor(a, dir + "/p.onnx");
    FAIL() << "accepted an inconsistent actor";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("layer 1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/p.onnx"));
}

}  // namespace
