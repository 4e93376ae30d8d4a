// sim2sim_test.cpp — the Bullet-vs-MuJoCo table: numbers by hand from two small trial files, the
// refusal to compare runs that started differently, file errors that name the place, and one real
// `--sim both` run (MuJoCo builds only).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <vector>
#include <fstream>
#include <sstream>
#include <string>

#include "eval/eval.hpp"
#include "policy.hpp"
#include "g1sim/g1sim.hpp"

namespace {

namespace fs = std::filesystem;
using namespace unirelo::eval;

std::string dir_for(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("unirelo_sim2sim_test_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

const char* kHeader = "policy,protocol,terrain,posture,seed,trial,template,reset_seed,stood,tts,fell,ttf,asm_cm,cte,rtsr_success,blew_up\n";

void write(const std::string& path, const std::string& body) { std::ofstream(path) << kHeader << body; }

TEST(Sim2Sim, TableNumbersByHand) {
  const std::string d = dir_for("hand");
  // four prone trials; A: 2 stood (TTS 2 and 4 s), one of them fell later (TTF 6 s); B: 1 stood (TTS 3 s)
  write(d + "/a.csv",
        "p,zero,flat,prone,0,0,4,11,1,2,0,,,,0,0\n"
        "p,zero,flat,prone,0,1,9,12,1,4,1,6,,,0,0\n"
        "p,zero,flat,prone,0,2,2,13,0,,0,,,,0,0\n"
        "p,zero,flat,prone,0,3,7,14,0,,0,,,,0,0\n");
  write(d + "/b.csv",
        "p,zero,flat,prone,0,0,4,11,0,,0,,,,0,0\n"
        "p,zero,flat,prone,0,1,9,12,1,3,0,,,,0,0\n"
        "p,zero,flat,prone,0,2,2,13,0,,0,,,,0,0\n"
        "p,zero,flat,prone,0,3,7,14,0,,0,,,,0,0\n");
  const std::string t = sim2sim_table(d + "/a.csv", "Bullet", d + "/b.csv", "MuJoCo");
  EXPECT_NE(t.find("SR % Bullet"), std::string::npos);
  EXPECT_NE(t.find("| p | zero | flat | prone | 4 | 50.0 | 25.0 | 3.00 | 3.00 | 25.0 | 0.0 | 6.00 | — | — | — |"),
            std::string::npos)
      << t;
}

TEST(Sim2Sim, RefusesRunsThatStartedDifferently) {
  const std::string d = dir_for("mismatch");
  write(d + "/a.csv", "p,zero,flat,prone,0,0,4,11,1,2,0,,,,0,0\np,zero,flat,prone,0,1,9,12,1,4,0,,,,0,0\n");
  write(d + "/b.csv", "p,zero,flat,prone,0,0,4,11,1,2,0,,,,0,0\np,zero,flat,prone,0,1,8,12,1,4,0,,,,0,0\n");
  try {
    (void)sim2sim_table(d + "/a.csv", "A", d + "/b.csv", "B");
    FAIL() << "compared runs with different start templates";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trial 2"), std::string::npos) << e.what();
  }
}

TEST(Sim2Sim, BadFilesNameFileLineAndColumn) {
  const std::string d = dir_for("bad");
  write(d + "/ok.csv", "p,zero,flat,prone,0,0,4,11,1,2,0,,,,0,0\n");
  write(d + "/nan.csv", "p,zero,flat,prone,0,0,4,11,1,two,0,,,,0,0\n");
  std::ofstream(d + "/cols.csv") << "policy,protocol\np,zero\n";
  auto message = [&](const std::string& b) {
    try {
      (void)sim2sim_table(d + "/ok.csv", "A", b, "B");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(d + "/nan.csv").find("nan.csv:2: column 'tts'"), std::string::npos) << message(d + "/nan.csv");
  EXPECT_NE(message(d + "/cols.csv").find("cols.csv:1: missing column 'terrain'"), std::string::npos);
  EXPECT_NE(message(d + "/absent.csv").find("absent.csv: cannot open"), std::string::npos);
}

TEST(Sim2Sim, BothEnginesFromTheSameStarts) {
  if (!g1sim::has_physics(g1sim::Physics::kMujoco)) GTEST_SKIP() << "built without MuJoCo";
  EvalOptions o;
  o.policies = {parse_policy_spec("zero")};
  o.protocol = Protocol::kZeroCommand;
  o.terrains = {"flat", "gravel"};
  o.postures = {"prone"};
  o.seeds = 1;
  o.trials = 2;
  o.horizon_s = 0.5;
  o.threads = 1;
  o.figures = false;
  o.sim = "both";
  o.out_dir = dir_for("run");
  ASSERT_EQ(run_eval(o), 0);
  for (const char* f : {"bullet/trials.csv", "mujoco/trials.csv", "sim2sim.md", "bullet/report.md"})
    EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / f)) << f;
  std::ifstream md(fs::path(o.out_dir) / "mujoco" / "report.md");
  std::stringstream ss;
  ss << md.rdbuf();
  EXPECT_NE(ss.str().find("physics mujoco"), std::string::npos);
  std::ifstream t(fs::path(o.out_dir) / "sim2sim.md");
  std::stringstream ts;
  ts << t.rdbuf();
  EXPECT_NE(ts.str().find("| zero | zero | gravel | prone | 2 |"), std::string::npos) << ts.str();
}

}  // namespace

namespace {

// The shipped get-up policy in both formats: the evaluator's ONNX reader and the
// TorchScript module give the same actions (also through the sidecar's action-scale mapping).
TEST(EvalPolicyFormats, ShippedOnnxActsLikeShippedTorchScript) {
  const std::string dir = std::string(UNIRELO_EVAL_SOURCE_DIR) + "/../policies/g1_getup_flat";
  if (!std::filesystem::exists(dir + "/policy.onnx")) GTEST_SKIP() << "no policy.onnx shipped (export without ONNX)";
  auto pt = unirelo::eval::make_policy(unirelo::eval::parse_policy_spec(dir + "/policy.pt"));
  auto ox = unirelo::eval::make_policy(unirelo::eval::parse_policy_spec(dir + "/policy.onnx"));
  EXPECT_NE(ox->describe().find("ONNX"), std::string::npos);
  std::mt19937 rng(2);
  std::normal_distribution<float> g(0.f, 1.f);
  const int n = 5;
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim) * n), a(29 * n), b(29 * n);
  for (auto& x : obs) x = g(rng);
  pt->act(obs.data(), n, a.data());
  ox->act(obs.data(), n, b.data());
  double worst = 0, size = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, double(std::abs(a[i] - b[i])));
    size = std::max(size, double(std::abs(a[i])));
  }
  EXPECT_LT(worst, 1e-4 * (1 + size)) << "largest action " << size;
  EXPECT_GT(size, 1e-3);  // not a trivially zero policy
}

}  // namespace
