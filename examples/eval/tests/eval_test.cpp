// eval_test.cpp — evaluator tests: table layout (golden), policy loading and the joint-map adapter,
// bad policy files, metric wiring on the real sim, determinism of run_eval.
#include <gtest/gtest.h>
#include <stdlib.h>  // mkdtemp
#include <torch/script.h>
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "eval/eval.hpp"
#include "g1sim/g1sim.hpp"
#include "policy.hpp"
#include "runner.hpp"
#include "eval_test_support.hpp"
#include "tables.hpp"
#include "unirelo/detail/tangent_frame.hpp"
#include "unirelo/support.hpp"

namespace fs = std::filesystem;
using namespace unirelo::eval;

namespace {

/// A fresh directory per call (mkdtemp), so two builds testing at once never share files.
fs::path temp_dir(const std::string& name) {
  std::string t = (fs::temp_directory_path() / ("unirelo_eval_test_" + name + "_XXXXXX")).string();
  if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + t);
  return t;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Saves a TorchScript module computing x @ W + b (W: in × out, b: out).
void save_affine_module(const fs::path& path, const torch::Tensor& w, const torch::Tensor& b) {
  torch::jit::Module m("FakeActor");
  m.register_parameter("w", w, false);
  m.register_parameter("b", b, false);
  m.define(R"(
def forward(self, x):
    return torch.matmul(x, self.w) + self.b
)");
  m.save(path.string());
}

using unirelo::eval::test::sim_templates;

#define REQUIRE_SIM() \
  if (sim_templates() < 0) GTEST_SKIP() << "g1sim not available (stub)"

unirelo::MeanStd<double> ms(double mean, double sd, int n = 2) {
  unirelo::MeanStd<double> m;
  m.mean = mean;
  m.std = sd;
  m.n = n;
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Tables
// ---------------------------------------------------------------------------------------------

TEST(EvalTables, Table2GoldenMarkdownAndCsv) {
  Table2 t;
  t.terrains = {"flat", "slope15"};
  t.rows = {"A", "B,c"};
  Stats s1;
  s1.sr_percent = ms(92.125, 0.68);
  s1.tts = ms(1.82, 0.06);
  s1.ttf = unirelo::MeanStd<double>{};  // nobody fell → N/A
  Stats s2;
  s2.sr_percent = ms(50, 0);
  s2.tts = ms(3.5, 0.25);
  s2.ttf = ms(0.9, 0.5);
  t.cells = {{s1, s2}, {s2, s1}};
  const std::string md = table2_markdown(t);
  const std::string want_md =
      "| Method | Flat SR\xE2\x86\x91 | Flat TTS\xE2\x86\x93 | Flat TTF\xE2\x86\x91 | Slope 15\xC2\xB0 SR\xE2\x86\x91 | "
      "Slope 15\xC2\xB0 TTS\xE2\x86\x93 | Slope 15\xC2\xB0 TTF\xE2\x86\x91 |\n"
      "|---|---:|---:|---:|---:|---:|---:|\n"
      "| A | 92.12 \xC2\xB1 0.68 | 1.82 \xC2\xB1 0.06 | N/A | 50.00 \xC2\xB1 0.00 | 3.50 \xC2\xB1 0.25 | 0.90 \xC2\xB1 0.50 |\n"
      "| B,c | 50.00 \xC2\xB1 0.00 | 3.50 \xC2\xB1 0.25 | 0.90 \xC2\xB1 0.50 | 92.12 \xC2\xB1 0.68 | 1.82 \xC2\xB1 0.06 | N/A |\n";
  EXPECT_EQ(md, want_md);
  const std::string csv = table2_csv(t);
  const std::string want_csv =
      "method,flat_SR_mean,flat_SR_std,flat_TTS_mean,flat_TTS_std,flat_TTF_mean,flat_TTF_std,"
      "slope15_SR_mean,slope15_SR_std,slope15_TTS_mean,slope15_TTS_std,slope15_TTF_mean,slope15_TTF_std\n"
      "A,92.1250,0.6800,1.8200,0.0600,N/A,,50.0000,0.0000,3.5000,0.2500,0.9000,0.5000\n"
      "\"B,c\",50.0000,0.0000,3.5000,0.2500,0.9000,0.5000,92.1250,0.6800,1.8200,0.0600,N/A,\n";
  EXPECT_EQ(csv, want_csv);
  const std::string tex = table2_latex(t);
  EXPECT_NE(tex.find("\\begin{tabular}{lcccccc}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\multicolumn{3}{c}{Flat}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\multicolumn{3}{c}{Slope $15^\\circ$}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\cmidrule(lr){5-7}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("A\n& $92.12_{\\pm0.68}$ & $1.82_{\\pm0.06}$ & N/A\n& $50.00_{\\pm0.00}$"), std::string::npos) << tex;
}

TEST(EvalTables, Table3GroupsPosturesAsRowGroups) {
  Table3 t;
  t.terrains = {"gravel"};
  t.postures = {"prone", "side"};
  t.rows = {"Full", "Hard-gated Routing"};
  Stats a;
  a.rtsr_percent = ms(99.6, 0.22);
  a.asm_cm = ms(3.5, 0.28);
  a.cte = ms(0.14, 0.04);
  Stats b;  // no trial reached 𝒯_u / 𝒯_c
  b.rtsr_percent = ms(0, 0);
  t.cells = {{{a}, {b}}, {{b}, {a}}};
  const std::string want =
      "| Variant | Gravel RTSR\xE2\x86\x91 | Gravel ASM\xE2\x86\x91 | Gravel CTE\xE2\x86\x93 |\n"
      "|---|---:|---:|---:|\n"
      "| **(1) Prone Initial Postures** | | | |\n"
      "| Full | 99.6 \xC2\xB1 0.2 | 3.50 \xC2\xB1 0.28 | 0.14 \xC2\xB1 0.04 |\n"
      "| Hard-gated Routing | 0.0 \xC2\xB1 0.0 | N/A | N/A |\n"
      "| **(2) Side Initial Postures** | | | |\n"
      "| Full | 0.0 \xC2\xB1 0.0 | N/A | N/A |\n"
      "| Hard-gated Routing | 99.6 \xC2\xB1 0.2 | 3.50 \xC2\xB1 0.28 | 0.14 \xC2\xB1 0.04 |\n";
  EXPECT_EQ(table3_markdown(t), want);
  const std::string csv = table3_csv(t);
  EXPECT_NE(csv.find("posture,variant,gravel_RTSR_mean,gravel_RTSR_std,gravel_ASM_mean"), std::string::npos);
  EXPECT_NE(csv.find("side,Hard-gated Routing,99.600,0.220,3.5000,0.2800,0.1400,0.0400\n"), std::string::npos);
  EXPECT_NE(csv.find("prone,Hard-gated Routing,0.000,0.000,N/A,,N/A,\n"), std::string::npos);
  const std::string tex = table3_latex(t);
  EXPECT_NE(tex.find("\\multicolumn{4}{l}{\\textbf{(2) Side Initial Postures}} \\\\\n\\cmidrule{1-4}"),
            std::string::npos) << tex;
  EXPECT_NE(tex.find("Full\n& $99.6_{\\pm0.2}$ & $3.50_{\\pm0.28}$ & $0.14_{\\pm0.04}$ \\\\"), std::string::npos) << tex;
}

TEST(EvalTables, TerrainTitles) {
  EXPECT_EQ(terrain_title("flat"), "Flat");
  EXPECT_EQ(terrain_title("gravel"), "Gravel");
  EXPECT_EQ(terrain_title("slope10"), "Slope 10\xC2\xB0");
  EXPECT_EQ(terrain_title("other"), "other");
}

// ---------------------------------------------------------------------------------------------
// Policy specs, sanity policies, TorchScript loading, joint map
// ---------------------------------------------------------------------------------------------

TEST(EvalPolicy, ParsePolicySpec) {
  const PolicySpec a = parse_policy_spec("Full UniReLo=/x/full.pt");
  EXPECT_EQ(a.label, "Full UniReLo");
  EXPECT_EQ(a.source, "/x/full.pt");
  const PolicySpec b = parse_policy_spec("/x/hard.pt");
  EXPECT_EQ(b.label, "hard");
  EXPECT_EQ(parse_policy_spec("zero").label, "zero");
  EXPECT_THROW((void)parse_policy_spec("=x.pt"), std::invalid_argument);
  EXPECT_THROW((void)parse_policy_spec("lbl="), std::invalid_argument);
}

TEST(EvalPolicy, ZeroPolicyOutputsZeros) {
  auto p = make_zero_policy();
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim) * 3, 1.0f), act(29 * 3, 7.0f);
  p->act(obs.data(), 3, act.data());
  for (float v : act) EXPECT_EQ(v, 0.0f);
}

TEST(EvalPolicy, UntrainedPolicyIsSeededSmallAndBatchConsistent) {
  auto p1 = make_untrained_policy(5), p2 = make_untrained_policy(5), p3 = make_untrained_policy(6);
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim) * 2);
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<float>(std::sin(0.37 * static_cast<double>(i)));
  std::vector<float> a1(58), a2(58), a3(58), single(29);
  p1->act(obs.data(), 2, a1.data());
  p2->act(obs.data(), 2, a2.data());
  p3->act(obs.data(), 2, a3.data());
  p1->act(obs.data() + g1sim::kObsDim, 1, single.data());  // env 1 alone = column 1 of the batch
  EXPECT_EQ(a1, a2);
  EXPECT_NE(a1, a3);
  double maxabs = 0, sumabs = 0;
  for (int j = 0; j < 29; ++j) {
    // GEMV vs GEMM summation order: equal up to float rounding.
    EXPECT_NEAR(single[static_cast<std::size_t>(j)], a1[static_cast<std::size_t>(29 + j)], 1e-6);
    maxabs = std::max(maxabs, std::abs(static_cast<double>(a1[static_cast<std::size_t>(j)])));
    sumabs += std::abs(static_cast<double>(a1[static_cast<std::size_t>(j)]));
  }
  EXPECT_GT(sumabs, 0.0);   // not the zero policy
  EXPECT_LT(maxabs, 0.1);   // output head scaled by 0.01
}

TEST(EvalPolicy, JointSubsetObsRowsFollowFrameLayout) {
  const std::vector<int> joints{3, 9};
  const auto rows = joint_subset_obs_rows(joints);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(g1sim::kHistory * (3 * 2 + 9)));
  EXPECT_EQ(rows[0], g1sim::kObsQ + 3);
  EXPECT_EQ(rows[2], g1sim::kObsQd + 3);
  EXPECT_EQ(rows[4], g1sim::kObsGb);
  EXPECT_EQ(rows[10], g1sim::kObsPrevAction + 3);
  EXPECT_EQ(rows[12], g1sim::kObsCommand);
  EXPECT_EQ(rows[15], g1sim::kFrameDim + g1sim::kObsQ + 3);  // second (older) frame
}

TEST(EvalPolicy, TorchScriptFullPolicyMatchesHandComputation) {
  const fs::path dir = temp_dir("full");
  torch::manual_seed(3);
  const torch::Tensor w = torch::randn({g1sim::kObsDim, 29}) * 0.01;
  const torch::Tensor b = torch::randn({29}) * 0.1;
  save_affine_module(dir / "actor.pt", w, b);
  auto p = load_torchscript_policy((dir / "actor.pt").string());
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim) * 2);
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<float>(std::cos(0.11 * static_cast<double>(i)));
  std::vector<float> act(58);
  p->act(obs.data(), 2, act.data());
  auto wa = w.accessor<float, 2>();
  auto ba = b.accessor<float, 1>();
  for (int e = 0; e < 2; ++e)
    for (int j = 0; j < 29; ++j) {
      double ref = ba[j];
      for (int i = 0; i < g1sim::kObsDim; ++i)
        ref += static_cast<double>(obs[static_cast<std::size_t>(e * g1sim::kObsDim + i)]) * wa[i][j];
      EXPECT_NEAR(act[static_cast<std::size_t>(e * 29 + j)], ref, 1e-4);
    }
}

namespace {
std::vector<std::string> names_without_wrists() {
  std::vector<std::string> names;
  for (int j = 0; j < 29; ++j) {
    const std::string n = g1sim::joint_names()[static_cast<std::size_t>(j)];
    if (n.find("wrist") == std::string::npos) names.push_back(n);
  }
  return names;
}
}  // namespace

TEST(EvalPolicy, JointMapAdapter23DofScattersAndConvertsScales) {
  if (std::string(g1sim::joint_names()[0]).empty()) GTEST_SKIP() << "g1sim joint names not available (stub)";
  const auto names = names_without_wrists();
  ASSERT_EQ(names.size(), 23u);
  const fs::path dir = temp_dir("dof23");
  const torch::Tensor b = torch::arange(1, 24, torch::kFloat32) * 0.1;  // output k = 0.1 (k+1)
  save_affine_module(dir / "p23.pt", torch::zeros({g1sim::kObsDim, 23}), b);
  {
    nlohmann::json j;  // policy trained with action scale 0.5 and its own default knee angle 0.4
    j["joint_names"] = names;
    j["action_scale"] = 0.5;
    std::vector<double> d(29, 0.0);
    const auto dsim = g1sim::default_pose();
    for (int i = 0; i < 29; ++i) d[static_cast<std::size_t>(i)] = dsim[static_cast<std::size_t>(i)];
    d[3] = 0.4;
    j["default_angles"] = d;
    std::ofstream(dir / "p23.json") << j.dump();
  }
  auto p = load_torchscript_policy((dir / "p23.pt").string());
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim), 0.0f), act(29, -9.0f);
  p->act(obs.data(), 1, act.data());
  const auto dsim = g1sim::default_pose();
  const double s_sim = g1sim::SimConfig{}.action_scale;
  int k = 0;
  for (int jj = 0; jj < 29; ++jj) {
    const std::string n = g1sim::joint_names()[static_cast<std::size_t>(jj)];
    if (n.find("wrist") != std::string::npos) {
      EXPECT_EQ(act[static_cast<std::size_t>(jj)], 0.0f) << n;
      continue;
    }
    const double a_pol = 0.1 * (k + 1);
    const double d_pol = jj == 3 ? 0.4 : dsim[static_cast<std::size_t>(jj)];
    // identical PD target: d_sim + s_sim a_sim = d_pol + s_pol a_pol
    EXPECT_NEAR(dsim[static_cast<std::size_t>(jj)] + s_sim * act[static_cast<std::size_t>(jj)], d_pol + 0.5 * a_pol, 1e-5)
        << n;
    ++k;
  }
}

TEST(EvalPolicy, PolicyWithOwnActionScaleSeesItsOwnPreviousActions) {
  if (std::string(g1sim::joint_names()[0]).empty()) GTEST_SKIP() << "g1sim joint names not available (stub)";
  const fs::path dir = temp_dir("scale05");
  // y_k = the previous-action row k of the newest frame: the policy echoes what it sees.
  torch::Tensor W = torch::zeros({g1sim::kObsDim, 29});
  for (int k = 0; k < 29; ++k) W[g1sim::kObsPrevAction + k][k] = 1.0f;
  save_affine_module(dir / "p.pt", W, torch::zeros({29}));
  {
    nlohmann::json j;
    std::vector<std::string> names;
    for (const char* n : g1sim::joint_names()) names.emplace_back(n);
    j["joint_names"] = names;
    j["action_scale"] = 0.5;  // twice the sim's: gain 2, offset 0
    std::ofstream(dir / "p.json") << j.dump();
  }
  auto p = load_torchscript_policy((dir / "p.pt").string());
  const double gain = 0.5 / g1sim::SimConfig{}.action_scale;
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim), 0.0f), act(29, -9.0f);
  for (int k = 0; k < 29; ++k)  // the sim stored a_sim = gain · a_pol with a_pol = 0.01 (k + 1)
    obs[static_cast<std::size_t>(g1sim::kObsPrevAction + k)] = static_cast<float>(gain * 0.01 * (k + 1));
  p->act(obs.data(), 1, act.data());
  for (int k = 0; k < 29; ++k)  // the policy saw a_pol and asked for it again: a_sim = gain · a_pol
    EXPECT_NEAR(act[static_cast<std::size_t>(k)], gain * 0.01 * (k + 1), 1e-6) << k;
}

TEST(EvalPolicy, ActionDim23ImpliesAllButTheWrists) {
  if (std::string(g1sim::joint_names()[0]).empty()) GTEST_SKIP() << "g1sim joint names not available (stub)";
  const std::vector<int> want{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 22, 23, 24, 25};
  EXPECT_EQ(g1_23dof_joints(), want);
  const fs::path dir = temp_dir("dim23");
  save_affine_module(dir / "p.pt", torch::zeros({g1sim::kObsDim, 23}), torch::ones({23}));
  std::ofstream(dir / "p.json") << R"({"action_dim": 23, "variant": "baseline23"})";
  auto p = load_torchscript_policy((dir / "p.pt").string());
  EXPECT_EQ(p->label_hint(), "baseline23");
  std::vector<float> obs(static_cast<std::size_t>(g1sim::kObsDim), 0.0f), act(29, -1.0f);
  p->act(obs.data(), 1, act.data());
  for (int j = 0; j < 29; ++j) {
    const bool mapped = std::find(want.begin(), want.end(), j) != want.end();
    EXPECT_FLOAT_EQ(act[static_cast<std::size_t>(j)], mapped ? 1.0f : 0.0f) << j;
  }
}

TEST(EvalPolicy, ChecksumInTheSidecarCatchesAChangedPolicyFile) {
  const fs::path dir = temp_dir("checksum");
  save_affine_module(dir / "policy.pt", torch::zeros({g1sim::kObsDim, 29}), torch::zeros({29}));
  std::string bytes = slurp(dir / "policy.pt");
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a 64 computed here independently
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[19];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  std::ofstream(dir / "policy.json") << "{\"policy_fnv1a64\": \"" << hex << "\", \"policy_bytes\": " << bytes.size() << "}";
  EXPECT_NO_THROW((void)load_torchscript_policy((dir / "policy.pt").string()));
  // one flipped bit in the stored weights' bytes
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  std::ofstream(dir / "policy.pt", std::ios::binary | std::ios::trunc) << bytes;
  try {
    (void)load_torchscript_policy((dir / "policy.pt").string());
    ADD_FAILURE() << "a changed policy file loaded";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    const std::string pre = "policy file \"" + (dir / "policy.pt").string() + "\" does not match its sidecar " +
                            (dir / "policy.json").string() + ": FNV-1a 64 checksum ";
    EXPECT_EQ(m.rfind(pre, 0), 0u) << m;
    EXPECT_NE(m.find(", the export recorded " + std::string(hex) + " (exported " + std::to_string(bytes.size()) +
                     " bytes, now " + std::to_string(bytes.size()) + "); the file changed after export"),
              std::string::npos)
        << m;
  }
}

TEST(EvalPolicy, BadPolicyFilesGiveClearErrors) {
  const fs::path dir = temp_dir("bad");
  auto message = [](const std::string& path) {
    try {
      (void)load_torchscript_policy(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message((dir / "missing.pt").string()).find("does not exist"), std::string::npos);
  std::ofstream(dir / "garbage.pt") << "this is not a zip archive";
  const std::string g = message((dir / "garbage.pt").string());
  EXPECT_NE(g.find("not a loadable TorchScript module"), std::string::npos) << g;
  EXPECT_NE(g.find("garbage.pt"), std::string::npos) << g;
  // Wrong output width (10 instead of 29).
  save_affine_module(dir / "narrow.pt", torch::zeros({g1sim::kObsDim, 10}), torch::zeros({10}));
  const std::string n = message((dir / "narrow.pt").string());
  EXPECT_NE(n.find("expected [1, 29]"), std::string::npos) << n;
  // Wrong input width.
  save_affine_module(dir / "wide.pt", torch::zeros({7, 29}), torch::zeros({29}));
  const std::string w = message((dir / "wide.pt").string());
  EXPECT_NE(w.find("fails on an input of shape [1, 480]"), std::string::npos) << w;
  // Sidecar with an unknown joint.
  save_affine_module(dir / "named.pt", torch::zeros({g1sim::kObsDim, 1}), torch::zeros({1}));
  std::ofstream(dir / "named.pt.json") << R"({"joint_names": ["left_tail_joint"]})";
  const std::string s = message((dir / "named.pt").string());
  EXPECT_NE(s.find("left_tail_joint"), std::string::npos) << s;
  // run_eval reports failure with a non-zero exit code.
  EvalOptions o;
  o.policies = {{"bad", (dir / "garbage.pt").string()}};
  o.out_dir = (dir / "out").string();
  EXPECT_NE(run_eval(o), 0);
}

// The trial seeds hash (a, b, c, d) with four SplitMix64 steps (unirelo::splitmix64); pinned values
// from an independent big-integer model, unchanged since the mixer moved to unirelo/random.hpp.
TEST(EvalSeeds, MixSeedIsFourSplitMix64Steps) {
  EXPECT_EQ(mix_seed(1, 0x5eed, 2), 0x2D7AC7EC3CD245EAull);
  EXPECT_EQ(mix_seed(7, 3, 5, 11), 0x53DD7579751BC4A4ull);
}

TEST(EvalOptions, RejectsBadValues) {
  EvalOptions o;
  o.policies = {{"zero", "zero"}};
  o.out_dir = temp_dir("badopts").string();
  o.terrains = {"moon"};
  EXPECT_NE(run_eval(o), 0);
  o.terrains = {"flat"};
  o.seeds = 0;
  EXPECT_NE(run_eval(o), 0);
}

// ---------------------------------------------------------------------------------------------
// On the simulation
// ---------------------------------------------------------------------------------------------

TEST(EvalSim, StandingStartWithZeroPolicyMatchesHandReplay) {
  REQUIRE_SIM();
  EvalOptions o;
  o.terrains = {"flat"};
  o.postures = {"standing"};
  o.seeds = 1;
  o.trials = 1;
  o.horizon_s = 4.0;
  o.domain_randomization = false;
  g1sim::VecEnv probe(sim_config(o, 1));
  const auto jobs = make_jobs(o, probe.templates());
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].template_index, -1);
  auto zero = make_zero_policy();
  const auto out = run_trials(*zero, false, jobs, o, nullptr);
  ASSERT_EQ(out.size(), 1u);
  const auto& r = out[0].result;
  EXPECT_FALSE(out[0].blew_up);

  // Independent replay of the same trial: same config, same reset, zero actions; the stable-upright
  // / fall rules and ASM recomputed here from the raw signals (support margin straight from the
  // library kernel, upright from h and o).
  g1sim::VecEnv env(sim_config(o, 1));
  g1sim::ResetSpec spec;
  spec.terrain = jobs[0].terrain;
  spec.template_index = -1;
  spec.seed = jobs[0].reset_seed;
  spec.standalone = true;  // as every evaluator trial (trial_reset_spec)
  env.reset(0, spec);
  const double dt = env.config().dt * env.config().decimation;
  const int steps = static_cast<int>(std::lround(o.horizon_s / dt));
  const int hold = static_cast<int>(std::lround(o.upright.t_hold / dt));
  std::vector<double> zeros(29, 0.0);
  int run = 0, stood_step = -1, fall_step = -1;
  double asm_sum = 0;
  int asm_n = 0;
  for (int k = 1; k <= steps; ++k) {
    env.step(zeros.data());
    const auto& s = env.signals(0);
    const auto frame = unirelo::make_tangent_frame<double>(s.lib.n_W);
    const double m = unirelo::support_margin(frame, s.lib.p_WFc, s.lib.corner_active, s.lib.num_corners,
                                             s.lib.p_WC).margin;
    if (fall_step > 0) continue;
    if (stood_step < 0) {
      run = (s.h >= o.upright.h_min && s.o >= o.upright.o_min) ? run + 1 : 0;
      if (run >= hold) {
        stood_step = k;
        asm_sum += m;
        ++asm_n;
      }
    } else if (s.h < o.upright.h_fall || s.o < o.upright.o_fall) {
      fall_step = k;
    } else {
      asm_sum += m;
      ++asm_n;
    }
  }
  // What really happens: the default standing pose is upright from the first step, so the stable-
  // upright condition is met after exactly the hold time (TTS = t_hold = 0.5 s) ...
  ASSERT_EQ(stood_step, hold);
  EXPECT_TRUE(r.stood);
  EXPECT_NEAR(r.tts, o.upright.t_hold, 1e-9);
  // ... and the tracker agrees with the replay on the secondary fall and the margin average. (With
  // the sim as of this writing the PD-held default pose tips forward and falls after ≈ 0.6 s;
  // the replay, not a constant, is the reference.)
  EXPECT_EQ(r.fell, fall_step > 0);
  if (fall_step > 0) {
    EXPECT_NEAR(r.ttf, (fall_step - stood_step) * dt, 1e-9);
  }
  ASSERT_GT(asm_n, 0);
  EXPECT_NEAR(r.asm_m, asm_sum / asm_n, 1e-9);
}

TEST(EvalSim, JointMapPolicyDrivesOnlyItsJoints) {
  REQUIRE_SIM();
  const fs::path dir = temp_dir("dof23sim");
  save_affine_module(dir / "p23.pt", torch::zeros({g1sim::kObsDim, 23}), torch::full({23}, 0.4f));
  {
    nlohmann::json j;
    j["joint_names"] = names_without_wrists();
    std::ofstream(dir / "p23.json") << j.dump();
  }
  auto p = load_torchscript_policy((dir / "p23.pt").string());
  EvalOptions o;
  o.domain_randomization = false;
  g1sim::VecEnv env(sim_config(o, 1));
  g1sim::ResetSpec spec;
  env.reset(0, spec);
  std::vector<float> act(29);
  for (int k = 0; k < 5; ++k) {
    p->act(env.observations(), 1, act.data());
    env.step(act.data());
  }
  const auto& sig = env.signals(0);
  const auto d = g1sim::default_pose();
  const double s = env.config().action_scale;
  for (int j = 0; j < 29; ++j) {
    const std::string n = g1sim::joint_names()[static_cast<std::size_t>(j)];
    const double want = n.find("wrist") != std::string::npos ? d[static_cast<std::size_t>(j)]
                                                             : d[static_cast<std::size_t>(j)] + s * 0.4;
    EXPECT_NEAR(sig.q_target[static_cast<std::size_t>(j)], want, 1e-6) << n;  // float action
  }
}

TEST(EvalSim, RunEvalIsDeterministicAndWritesAllOutputs) {
  REQUIRE_SIM();
  EvalOptions o;
  o.policies = {{"zero", "zero"}, {"untrained", "untrained"}};
  o.terrains = {"flat", "slope15"};
  // Prone starts when the template file exists; the standing start (untrained falls) always.
  o.postures = {"standing"};
  if (sim_templates() > 0) o.postures.push_back("prone");
  const int n_post = static_cast<int>(o.postures.size());
  o.fig9_posture = o.postures.back();
  o.seeds = 2;
  o.trials = 2;
  o.horizon_s = 1.0;
  o.base_seed = 11;
  const fs::path d1 = temp_dir("det1"), d2 = temp_dir("det2");
  o.out_dir = d1.string();
  ASSERT_EQ(run_eval(o), 0);
  o.out_dir = d2.string();
  o.threads = 1;  // thread count must not matter
  ASSERT_EQ(run_eval(o), 0);
  for (const char* f : {"table2.md", "table2.csv", "table3.md", "table3.csv", "trials.csv", "fig3_gates.csv",
                        "fig5_heightmap.csv", "fig6_series.csv", "fig7_profile.csv", "fig9_trace.csv"}) {
    ASSERT_TRUE(fs::exists(d1 / f)) << f;
    EXPECT_EQ(slurp(d1 / f), slurp(d2 / f)) << f;
  }
  const std::string t2 = slurp(d1 / "table2.md");
  EXPECT_NE(t2.find("| zero |"), std::string::npos);
  EXPECT_NE(t2.find("| untrained |"), std::string::npos);
  // 2 policies × 2 protocols × 2 terrains × postures × 2 seeds × 2 trials + header.
  const std::string trials = slurp(d1 / "trials.csv");
  EXPECT_EQ(std::count(trials.begin(), trials.end(), '\n'), 1 + 2 * 2 * 2 * n_post * 2 * 2);
  // Table II by start posture: one row per (policy, posture); each SR equals the mean over seeds of
  // that seed's share of stood trials, recomputed here from trials.csv.
  ASSERT_TRUE(fs::exists(d1 / "table2_postures.csv"));
  EXPECT_EQ(slurp(d1 / "table2_postures.csv"), slurp(d2 / "table2_postures.csv"));
  EXPECT_NE(slurp(d1 / "report.md").find("Table II by start posture"), std::string::npos);
  {
    std::map<std::string, std::map<int, std::pair<int, int>>> per;  // "policy · posture|terrain" -> seed -> (stood, n)
    std::istringstream rows(trials);
    std::string line;
    std::getline(rows, line);
    while (std::getline(rows, line)) {
      std::vector<std::string> f;
      std::istringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
      ASSERT_GE(f.size(), 9u);
      if (f[1] != "zero") continue;  // protocol A only
      auto& c = per[f[0] + " · " + f[3] + "|" + f[2]][std::stoi(f[4])];
      c.first += f[8] == "1";
      c.second += 1;
    }
    std::istringstream tab(slurp(d1 / "table2_postures.csv"));
    std::getline(tab, line);  // method,flat_SR_mean,...,slope15_SR_mean,...
    int checked = 0;
    while (std::getline(tab, line)) {
      std::vector<std::string> f;
      std::istringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
      ASSERT_GE(f.size(), 1u + 6 + 2);  // a trailing empty cell (TTF N/A) is not split off
      for (int k = 0; k < 2; ++k) {
        const auto& seeds = per.at(f[0] + "|" + o.terrains[static_cast<std::size_t>(k)]);
        double mean = 0;
        for (const auto& [seed, c] : seeds) mean += 100.0 * c.first / c.second;
        mean /= static_cast<double>(seeds.size());
        EXPECT_NEAR(std::stod(f[static_cast<std::size_t>(1 + 6 * k)]), mean, 1e-3) << line;
        ++checked;
      }
    }
    EXPECT_EQ(checked, 2 * n_post * 2);
  }
  // A different base seed changes the reset seeds.
  o.base_seed = 12;
  const fs::path d3 = temp_dir("det3");
  o.out_dir = d3.string();
  o.figures = false;
  ASSERT_EQ(run_eval(o), 0);
  EXPECT_NE(slurp(d1 / "trials.csv"), slurp(d3 / "trials.csv"));
}
