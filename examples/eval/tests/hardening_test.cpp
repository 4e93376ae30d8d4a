// hardening_test.cpp — issue 22 on the evaluator: trials independent of batching (trials.csv rows
// and recorded trajectories the same for any --trials / --batch-envs / --threads), `unirelo rollout`
// replaying a trial bit for bit, range-checked flags with the range in the message, refused special
// files and malformed sidecars, NaN policies refused at load, and blown-up evaluations reported.
#include <gtest/gtest.h>
#include <stdlib.h>  // mkdtemp
#include <sys/stat.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "eval/eval.hpp"
#include "eval/rollout.hpp"
#include "g1sim/g1sim.hpp"
#include "policy.hpp"
#include "runner.hpp"
#include "eval_test_support.hpp"

namespace fs = std::filesystem;
using namespace unirelo::eval;

namespace {

fs::path temp_dir(const std::string& name) {
  std::string t = (fs::temp_directory_path() / ("unirelo_hardening_test_" + name + "_XXXXXX")).string();
  if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + t);
  return t;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

using unirelo::eval::test::sim_templates;

#define REQUIRE_TEMPLATES() \
  if (sim_templates() <= 0) GTEST_SKIP() << "g1sim or its fallen-pose templates not available"

/// run_eval's exit code and what it wrote to stderr.
std::pair<int, std::string> eval_with_stderr(const EvalOptions& o) {
  std::ostringstream err;
  auto* old = std::cerr.rdbuf(err.rdbuf());
  const int rc = run_eval(o);
  std::cerr.rdbuf(old);
  return {rc, err.str()};
}

std::pair<int, std::string> rollout_with_stderr(const RolloutOptions& o) {
  std::ostringstream err;
  auto* old = std::cerr.rdbuf(err.rdbuf());
  const int rc = run_rollout(o);
  std::cerr.rdbuf(old);
  return {rc, err.str()};
}

/// The CLI11 error of parsing `args` after the evaluator's (or the rollout's) flags, "" if it parses.
std::string cli_error(const std::vector<std::string>& args, bool rollout = false) {
  CLI::App app;
  EvalOptions eo;
  RolloutOptions ro;
  if (rollout) add_rollout_cli_options(app, ro);
  else add_eval_cli_options(app, eo);
  std::vector<std::string> rev(args.rbegin(), args.rend());  // CLI11 takes the arguments reversed
  try {
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

/// trials.csv rows keyed by "policy,protocol,terrain,posture,seed,trial".
std::map<std::string, std::string> trial_rows(const fs::path& csv) {
  std::map<std::string, std::string> rows;
  std::istringstream in(slurp(csv));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::size_t at = 0;
    for (int k = 0; k < 6; ++k) at = line.find(',', at) + 1;
    rows[line.substr(0, at)] = line;
  }
  return rows;
}

/// The trajectory of every recorded trial (file name → frames), without the header (it names the
/// run's options).
std::map<std::string, std::vector<float>> recorded(const fs::path& dir) {
  std::map<std::string, std::vector<float>> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".rollout") out[e.path().filename().string()] = read_rollout(e.path().string()).data;
  return out;
}

/// Saves a TorchScript module computing x @ W + b, optionally through `extra` (e.g. a NaN source).
void save_module(const fs::path& path, const torch::Tensor& w, const torch::Tensor& b, const std::string& expr) {
  torch::jit::Module m("FakeActor");
  m.register_parameter("w", w, false);
  m.register_parameter("b", b, false);
  m.define("def forward(self, x):\n    return " + expr + "\n");
  m.save(path.string());
}

void save_zero_actor(const fs::path& path) {
  save_module(path, torch::zeros({g1sim::kObsDim, 29}), torch::zeros({29}), "torch.matmul(x, self.w) + self.b");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Trials independent of batching
// ---------------------------------------------------------------------------------------------

// Every trial draws its reset, DR, delay, pushes and observation noise from its own stream and runs
// in a fresh world, and the policy acts on one env at a time: so the same trial gives the same row
// (and the same frames, bit for bit) whatever else runs in its batch.
TEST(EvalBatching, TrialsCsvRowsAndFramesDoNotDependOnTrialsBatchOrThreads) {
  REQUIRE_TEMPLATES();
  EvalOptions o;
  o.policies = {{"untrained", "untrained"}};  // batched Eigen products: rounding would show
  o.protocol = Protocol::kZeroCommand;
  o.terrains = {"gravel", "slope10"};
  o.postures = {"prone", "standing"};
  o.seeds = 2;
  o.horizon_s = 0.6;
  o.pushes = true;  // the push stream too
  o.figures = false;
  o.base_seed = 880027;
  struct Run {
    int trials, batch, threads;
    fs::path dir;
  };
  std::vector<Run> runs = {{2, 64, 0, {}}, {5, 64, 0, {}}, {5, 3, 1, {}}, {2, 1, 2, {}}};
  for (auto& r : runs) {
    r.dir = temp_dir("batching");
    o.trials = r.trials;
    o.batch_envs = r.batch;
    o.threads = r.threads;
    o.out_dir = r.dir.string();
    o.record_dir = (r.dir / "rec").string();
    ASSERT_EQ(run_eval(o), 0) << r.trials << " trials, batch " << r.batch;
  }
  const auto base_rows = trial_rows(runs[0].dir / "trials.csv");
  const auto base_frames = recorded(runs[0].dir / "rec");
  ASSERT_EQ(base_rows.size(), 2u * 2 * 2 * 2);
  ASSERT_EQ(base_frames.size(), base_rows.size());
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const auto rows = trial_rows(runs[k].dir / "trials.csv");
    const auto frames = recorded(runs[k].dir / "rec");
    EXPECT_EQ(rows.size(), 2u * 2 * 2 * static_cast<std::size_t>(runs[k].trials));
    for (const auto& [key, row] : base_rows) {
      ASSERT_TRUE(rows.count(key)) << key;
      EXPECT_EQ(rows.at(key), row) << "run " << k;
    }
    for (const auto& [file, data] : base_frames) {
      ASSERT_TRUE(frames.count(file)) << file;
      EXPECT_TRUE(frames.at(file) == data) << file << " differs in run " << k << " (" << runs[k].trials
                                            << " trials, batch " << runs[k].batch << ")";
    }
  }
  // The frames do depend on the trial: two trials of one cell are not the same run.
  EXPECT_FALSE(base_frames.at("untrained_zero_gravel_prone_s0_t0.rollout") ==
               base_frames.at("untrained_zero_gravel_prone_s0_t1.rollout"));
}

TEST(EvalBatching, RolloutReplaysAnyTrialOfAnEvaluationBitForBit) {
  REQUIRE_TEMPLATES();
  const fs::path dir = temp_dir("replay");
  EvalOptions o;
  o.policies = {{"untrained", "untrained"}};
  o.protocol = Protocol::kContinuousCommand;
  o.terrains = {"flat", "gravel"};
  o.postures = {"supine"};
  o.seeds = 2;
  o.trials = 3;
  o.batch_envs = 4;
  o.horizon_s = 0.5;
  o.base_seed = 7;
  o.figures = false;
  o.out_dir = dir.string();
  o.record_dir = (dir / "rec").string();
  ASSERT_EQ(run_eval(o), 0);
  RolloutOptions ro;
  ro.policy = "untrained";
  ro.terrain = "gravel";
  ro.posture = "supine";
  ro.seconds = 0.5;
  ro.seed = 7;
  ro.seed_index = 1;
  ro.trial = 2;
  ro.command_protocol = true;
  ro.out = (dir / "one.rollout").string();
  ASSERT_EQ(run_rollout(ro), 0);
  const Rollout a = read_rollout((dir / "rec" / "untrained_command_gravel_supine_s1_t2.rollout").string());
  const Rollout b = read_rollout(ro.out);
  ASSERT_EQ(a.frames, b.frames);
  EXPECT_TRUE(a.data == b.data);
  EXPECT_EQ(a.header.at("trial").at("reset_seed"), b.header.at("trial").at("reset_seed"));
  EXPECT_EQ(a.header.at("trial").at("template"), b.header.at("trial").at("template"));
  // another trial is another trajectory
  ro.trial = 1;
  ASSERT_EQ(run_rollout(ro), 0);
  EXPECT_FALSE(read_rollout(ro.out).data == a.data);
}

// ---------------------------------------------------------------------------------------------
// Flags: ranges in the message, duplicates, specs
// ---------------------------------------------------------------------------------------------

TEST(EvalFlags, NumericFlagsAreRangeCheckedWithTheRangeInTheMessage) {
  EXPECT_EQ(cli_error({"--threads", "100000"}), "--threads: 100000 is outside [0, 256]");
  EXPECT_EQ(cli_error({"--horizon", "1e8"}), "--horizon: 1e8 is outside [0.02, 3600]");
  EXPECT_EQ(cli_error({"--horizon", "4.3e7"}), "--horizon: 4.3e7 is outside [0.02, 3600]");
  EXPECT_EQ(cli_error({"--horizon", "1e300"}), "--horizon: 1e300 is outside [0.02, 3600]");
  EXPECT_EQ(cli_error({"--horizon", "nan"}), "--horizon: nan is outside [0.02, 3600]");
  EXPECT_EQ(cli_error({"--trials", "2000000000"}), "--trials: 2000000000 is outside [1, 100000]");
  EXPECT_EQ(cli_error({"--seeds", "2147483647"}), "--seeds: 2147483647 is outside [1, 1000]");
  EXPECT_EQ(cli_error({"--batch-envs", "0"}), "--batch-envs: 0 is outside [1, 4096]");
  EXPECT_EQ(cli_error({"--fig9-a", "99"}), "--fig9-a: 99 is outside [0, 63]");
  EXPECT_EQ(cli_error({"--record-trials", "-5"}), "--record-trials: -5 is outside [0, 100000]");
  EXPECT_EQ(cli_error({"--seed", "-1"}), "--seed: \"-1\" is not a whole number in [0, 18446744073709551615]");
  EXPECT_EQ(cli_error({"--forward-cmd", "1e300"}), "--forward-cmd: 1e300 is outside [-5, 5]");
  EXPECT_EQ(cli_error({"--trials", "abc"}), "--trials: \"abc\" is not a number in [1, 100000]");
  EXPECT_EQ(cli_error({"--threads", "2", "--horizon", "6", "--trials", "32", "--seed", "880027"}), "");
  // rollout
  EXPECT_EQ(cli_error({"--seconds", "1e300"}, true), "--seconds: 1e300 is outside [0.02, 3600]");
  EXPECT_EQ(cli_error({"--trial", "2000000000"}, true), "--trial: 2000000000 is outside [0, 99999]");
  EXPECT_EQ(cli_error({"--seed", "-1"}, true), "--seed: \"-1\" is not a whole number in [0, 18446744073709551615]");
  EXPECT_EQ(cli_error({"--seed-index", "1000"}, true), "--seed-index: 1000 is outside [0, 999]");
  EXPECT_EQ(cli_error({"--yaw-cmd", "9"}, true), "--yaw-cmd: 9 is outside [-5, 5]");
  EXPECT_EQ(cli_error({"--lateral-cmd", "-1e300"}, true), "--lateral-cmd: -1e300 is outside [-5, 5]");
}

TEST(EvalFlags, EmptyPolicySpecsAreParseErrorsNotAborts) {
  EXPECT_EQ(cli_error({"--policy", "=zero"}),
            "--policy: policy \"=zero\" needs a non-empty LABEL=SOURCE or SOURCE (zero, untrained, a .pt or .onnx file)");
  EXPECT_EQ(cli_error({"--policy", ""}),
            "--policy: policy \"\" needs a non-empty LABEL=SOURCE or SOURCE (zero, untrained, a .pt or .onnx file)");
  RolloutOptions ro;
  ro.policy = "=zero";
  ro.out = (temp_dir("spec") / "x.rollout").string();
  const auto [rc, err] = rollout_with_stderr(ro);
  EXPECT_EQ(rc, 2);
  EXPECT_TRUE(contains(err, "policy \"=zero\" needs a non-empty LABEL=SOURCE")) << err;
}

TEST(EvalFlags, HelpSaysOnnxWorksToo) {
  CLI::App app;
  EvalOptions o;
  add_eval_cli_options(app, o);
  EXPECT_TRUE(contains(app.help(), "ONNX .onnx")) << app.help();
}

TEST(EvalOptions, OptionsSetInCodeMeetTheSameBoundsAndDuplicatesAreRefused) {
  EvalOptions o;
  o.policies = {{"zero", "zero"}};
  o.out_dir = temp_dir("bounds").string();
  o.terrains = {"flat"};
  o.postures = {"standing"};
  auto expect = [&](EvalOptions x, const std::string& msg) {
    const auto [rc, err] = eval_with_stderr(x);
    EXPECT_EQ(rc, 2);
    EXPECT_EQ(err, "unirelo eval: error: " + msg + "\n");
  };
  EvalOptions x = o;
  x.terrains = {"flat", "flat"};
  expect(x, "--terrains lists \"flat\" twice (each trial would run twice)");
  x = o;
  x.postures = {"prone", "prone"};
  expect(x, "--postures lists \"prone\" twice (each trial would run twice)");
  x = o;
  x.policies = {{"p", "zero"}, {"p", "untrained"}};
  expect(x, "two policies are labelled \"p\" (zero and untrained); name them with LABEL=SOURCE");
  x = o;
  x.fig9_policy_a = 99;
  expect(x, "--fig9-a 99 is outside [0, 0]");
  x = o;
  x.record_trials = -5;
  expect(x, "--record-trials -5 is outside [0, 100000]");
  x = o;
  x.threads = 100000;
  expect(x, "--threads 100000 is outside [0, 256]");
  x = o;
  x.horizon_s = 1e8;
  expect(x, "--horizon 1e+08 is outside [0.02, 3600]");
  x = o;
  x.trials = 2000000000;
  expect(x, "--trials 2000000000 is outside [1, 100000]");
  x = o;
  x.seeds = 1000;
  x.trials = 100000;
  expect(x, "1 terrains x 1 postures x 1000 seeds x 100000 trials = 1e+08 trials per policy, more than 10000000");
  RolloutOptions ro;
  ro.out = (temp_dir("rollout_bounds") / "x.rollout").string();
  ro.trial = 2000000000;
  auto [rc, err] = rollout_with_stderr(ro);
  EXPECT_EQ(rc, 2);
  EXPECT_EQ(err, "unirelo rollout: error: --trial 2000000000 is outside [0, 99999]\n");
  ro.trial = 0;
  ro.seconds = 1e300;
  std::tie(rc, err) = rollout_with_stderr(ro);
  EXPECT_EQ(err, "unirelo rollout: error: --horizon 1e+300 is outside [0.02, 3600]\n");
}

// ---------------------------------------------------------------------------------------------
// Special files, sidecars, NaN weights
// ---------------------------------------------------------------------------------------------

TEST(EvalFiles, SpecialFilesAreRefusedBeforeAnyOpen) {
  const fs::path dir = temp_dir("fifo");
  for (const char* name : {"p.pt", "p.onnx"}) {
    const fs::path fifo = dir / name;
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    PolicySpec spec{"p", fifo.string(), false};
    EXPECT_EQ(error_of([&] { (void)make_policy(spec); }),
              "policy file \"" + fifo.string() + "\" is not a regular file (a directory, FIFO or device)");
  }
  PolicySpec dev{"p", "/dev/zero", false};
  EXPECT_EQ(error_of([&] { (void)make_policy(dev); }),
            "policy file \"/dev/zero\" is not a regular file (a directory, FIFO or device)");
  // a FIFO sidecar beside a real policy file
  save_zero_actor(dir / "actor.pt");
  ASSERT_EQ(::mkfifo((dir / "actor.json").c_str(), 0600), 0);
  EXPECT_EQ(error_of([&] { (void)load_torchscript_policy((dir / "actor.pt").string()); }),
            "sidecar \"" + (dir / "actor.json").string() + "\" is not a regular file (a directory, FIFO or device)");
  // --model: a FIFO and /dev/zero
  const fs::path model_fifo = dir / "model.urdf";
  ASSERT_EQ(::mkfifo(model_fifo.c_str(), 0600), 0);
  for (const std::string& m : {model_fifo.string(), std::string("/dev/zero")}) {
    EvalOptions o;
    o.model_path = m;
    EXPECT_EQ(error_of([&] { g1sim::VecEnv env(sim_config(o, 1)); }),
              "g1sim: model '" + m + "': not a regular file (a directory, FIFO or device); --model takes a URDF file");
  }
}

TEST(EvalFiles, MalformedSidecarsAreRefusedWithTheValue) {
  const fs::path dir = temp_dir("sidecar");
  save_zero_actor(dir / "policy.pt");
  const std::string pt = (dir / "policy.pt").string(), side = (dir / "policy.json").string();
  auto with = [&](const std::string& json) {
    std::ofstream(side) << json;
    return error_of([&] { (void)load_torchscript_policy(pt); });
  };
  EXPECT_EQ(with("[1,2,3]"), "sidecar " + side + " is not a JSON object (it holds a array); `unirelo export` writes "
                                                 "{\"obs_dim\": ..., \"policy_fnv1a64\": ...}");
  EXPECT_EQ(with("{\"obs_indices\": [0.5, 1]}"),
            "sidecar " + side + ": obs_indices entry 0.5 is not an integer in [0, 479]");
  EXPECT_EQ(with("{\"obs_indices\": [480]}"), "sidecar " + side + ": obs_indices entry 480 is outside [0, 479]");
  EXPECT_EQ(with("{\"action_scale\": 0}"), "sidecar " + side + ": \"action_scale\" entry 0 is outside [0.001, 10]");
  EXPECT_EQ(with("{\"action_scale\": 1e300}"), "sidecar " + side + ": \"action_scale\" entry inf is outside [0.001, 10]");
  EXPECT_EQ(with("{\"default_joint_angles\": 1e300}"),
            "sidecar " + side + ": \"default_joint_angles\" entry inf is outside [-6.3, 6.3]");
  EXPECT_EQ(with("{\"obs_dim\": 1e20}"),
            "sidecar " + side + ": obs_dim 1e+20 but the evaluator feeds 480 inputs (set \"obs_indices\" or \"obs\": "
                                "\"joint_subset\")");
  EXPECT_EQ(with("{\"action_dim\": 1e20}"), "sidecar " + side + ": action_dim 1e+20 is not an integer in [1, 29]");
  EXPECT_EQ(with("{\"obs_dim\": 480, \"action_scale\": 0.25}"), "(no error)");
}

// A policy trained with the gait clock: its sidecar gives it the clock, the evaluator's env for it
// carries the two rows, and an env without them is refused by name. The module's first action is
// the sine row itself, so what the policy read is visible in its output.
TEST(EvalFiles, AGaitClockSidecarGivesThePolicyItsClockRows) {
  if (sim_templates() < 0) GTEST_SKIP() << "g1sim not available";
  const fs::path dir = temp_dir("clock");
  const int D = g1sim::kObsDim + g1sim::kClockDim;
  torch::Tensor w = torch::zeros({D, 29});
  w[g1sim::kObsDim][0] = 1.0f;
  save_module(dir / "policy.pt", w, torch::zeros({29}), "torch.matmul(x, self.w) + self.b");
  std::ofstream(dir / "policy.json") << "{\"obs_dim\": 482, \"gait_clock\": {\"period_s\": 0.8, \"min_command\": 0.1}}";
  auto p = load_torchscript_policy((dir / "policy.pt").string());
  ASSERT_TRUE(p->gait_clock().enabled);
  EXPECT_EQ(p->gait_clock().period, 0.8);
  EXPECT_EQ(p->obs_dim(), D);
  EvalOptions o;
  o.domain_randomization = false;
  g1sim::VecEnv env(sim_config(o, 1, p->gait_clock()));
  ASSERT_EQ(env.obs_dim(), D);
  g1sim::ResetSpec spec;
  spec.command = Eigen::Vector3d(0.5, 0, 0);
  env.reset(0, spec);
  std::vector<float> a(29, 0.f);
  for (int k = 0; k < 9; ++k) {
    act_per_env(*p, env.observations(), env.obs_dim(), 1, a.data());
    EXPECT_FLOAT_EQ(a[0], env.observations()[g1sim::kObsDim]) << "step " << k;
    EXPECT_NEAR(a[0], std::sin(2 * M_PI * k * 0.02 / 0.8), 1e-5) << "step " << k;
    a.assign(29, 0.f);
    env.step(a.data());
  }
  g1sim::VecEnv plain(sim_config(o, 1));
  EXPECT_NE(error_of([&] { act_per_env(*p, plain.observations(), plain.obs_dim(), 1, a.data()); }).find("gait clock"),
            std::string::npos);
  // Trained at action scale 0.5 (the sim's is 0.25): the previous-action rows are unmapped in the
  // 482-row column, the clock rows untouched, and the output doubled into sim units.
  std::ofstream(dir / "policy.json") << "{\"obs_dim\": 482, \"action_scale\": 0.5, \"gait_clock\": {\"period_s\": 0.8, "
                                        "\"min_command\": 0.1}}";
  auto p2 = load_torchscript_policy((dir / "policy.pt").string());
  env.step(a.data());
  act_per_env(*p2, env.observations(), env.obs_dim(), 1, a.data());
  EXPECT_FLOAT_EQ(a[0], 2.0f * env.observations()[g1sim::kObsDim]);
  EXPECT_NE(a[0], 0.0f);
  // malformed clocks
  const std::string pt = (dir / "policy.pt").string(), side = (dir / "policy.json").string();
  auto with = [&](const std::string& json) {
    std::ofstream(side) << json;
    return error_of([&] { (void)load_torchscript_policy(pt); });
  };
  EXPECT_EQ(with("{\"gait_clock\": 3}"), "sidecar " + side + ": \"gait_clock\" needs a number \"period_s\" (value 3)");
  EXPECT_EQ(with("{\"gait_clock\": {\"period_s\": 0, \"min_command\": 0.1}}"),
            "sidecar " + side + ": \"gait_clock\".period_s = 0 is outside [0.001, 10]");
  EXPECT_EQ(with("{\"gait_clock\": {\"period_s\": 0.8}}"),
            "sidecar " + side + ": \"gait_clock\" needs a number \"min_command\" (value {\"period_s\":0.8})");
  EXPECT_EQ(with("{\"obs_dim\": 480, \"gait_clock\": {\"period_s\": 0.8, \"min_command\": 0.1}}"),
            "sidecar " + side + ": obs_dim 480 but the evaluator feeds 482 inputs (set \"obs_indices\" or \"obs\": "
                                "\"joint_subset\")");
}

TEST(EvalFiles, ChecksumsWithTheStandardAndTheOlderFnvBasisBothVerify) {
  const fs::path dir = temp_dir("fnv");
  save_zero_actor(dir / "policy.pt");
  const std::string bytes = slurp(dir / "policy.pt");
  auto fnv = [&](std::uint64_t h) {
    for (const unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    char hex[19];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    return std::string(hex);
  };
  const std::string standard = fnv(14695981039346656037ull), legacy = fnv(1469598103934665603ull);
  ASSERT_NE(standard, legacy);
  for (const auto& sum : {standard, legacy}) {
    std::ofstream(dir / "policy.json") << "{\"policy_fnv1a64\": \"" << sum << "\"}";
    EXPECT_EQ(error_of([&] { (void)load_torchscript_policy((dir / "policy.pt").string()); }), "(no error)") << sum;
  }
  std::ofstream(dir / "policy.json") << "{\"policy_fnv1a64\": \"0123456789abcdef\"}";
  EXPECT_TRUE(contains(error_of([&] { (void)load_torchscript_policy((dir / "policy.pt").string()); }),
                       "does not match its sidecar"));
  // The standard basis is what standard tools compute: FNV-1a 64 of "a" is af63dc4c8601ec8c.
  std::uint64_t h = 14695981039346656037ull;
  h = (h ^ 'a') * 1099511628211ull;
  EXPECT_EQ(h, 0xaf63dc4c8601ec8cull);
}

TEST(EvalFiles, NonFiniteWeightsAreRefusedAtLoad) {
  const fs::path dir = temp_dir("nan");
  auto w = torch::zeros({g1sim::kObsDim, 29});
  w[3][4] = std::numeric_limits<float>::quiet_NaN();
  w[5][6] = std::numeric_limits<float>::infinity();
  save_module(dir / "nan.pt", w, torch::zeros({29}), "torch.matmul(x, self.w) + self.b");
  EXPECT_EQ(error_of([&] { (void)load_torchscript_policy((dir / "nan.pt").string()); }),
            "policy file \"" + (dir / "nan.pt").string() + "\": parameter 'w' holds 2 non-finite value(s) (NaN or inf) "
            "of 13920; export it again from a finite checkpoint");
}

// An evaluation whose trials blow up says so first (stderr and the top of report.md) and exits 3
// when every trial of a policy did.
TEST(EvalBlowups, AllTrialsBlowingUpIsReportedFirstAndFails) {
  if (sim_templates() < 0) GTEST_SKIP() << "g1sim not available";
  const fs::path dir = temp_dir("blowup");
  // finite weights, NaN actions: log of a negative number
  save_module(dir / "nan_actions.pt", torch::zeros({g1sim::kObsDim, 29}), torch::zeros({29}),
              "torch.log(torch.matmul(x, self.w) + self.b - 1.0)");
  EvalOptions o;
  o.policies = {{"zero", "zero"}, {"broken", (dir / "nan_actions.pt").string()}};
  o.protocol = Protocol::kZeroCommand;
  o.terrains = {"flat"};
  o.postures = {"standing"};
  o.seeds = 1;
  o.trials = 2;
  o.horizon_s = 0.1;
  o.figures = false;
  o.out_dir = (dir / "out").string();
  const auto [rc, err] = eval_with_stderr(o);
  EXPECT_EQ(rc, 3);
  EXPECT_TRUE(contains(err, "[eval] warning: broken protocol A: 2 of 2 trials blew up")) << err;
  EXPECT_TRUE(contains(err, "unirelo eval: error: every trial blew up (broken protocol A: 2 of 2 trials)")) << err;
  const std::string report = slurp(dir / "out" / "report.md");
  const auto warn = report.find("**Warning: trials blew up**");
  ASSERT_NE(warn, std::string::npos) << report;
  EXPECT_LT(warn, report.find("## Table II"));
  EXPECT_TRUE(contains(report, "- broken protocol A: 2 of 2 trials\n"));
  // the zero policy alone: no blow-up, exit 0, no warning
  o.policies = {{"zero", "zero"}};
  o.out_dir = (dir / "ok").string();
  EXPECT_EQ(eval_with_stderr(o).first, 0);
  EXPECT_FALSE(contains(slurp(dir / "ok" / "report.md"), "Warning"));
}
