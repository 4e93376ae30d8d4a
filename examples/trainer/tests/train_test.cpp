// train_test.cpp — the learner end to end on the fake env: bit-identical resume, variants, NaN
// guards, checkpoint damage/mismatch errors, TorchScript export (C++ and, if present, Python), and
// a learning signal (trained policy beats the untrained one on the fake task).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <map>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <torch/script.h>

#include <limits>

#include "trainer/app.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/fake_env.hpp"
#include "trainer/rl_core.hpp"
#include "trainer/trainer.hpp"
#include "test_support.hpp"

extern char** environ;

namespace {

using namespace trainer;
using test::error_of;

/// A fresh directory per call (mkdtemp), so two builds testing at once never share files.
std::string test_dir(const std::string& name) { return test::fresh_dir("unirelo_train_test_" + name); }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Runs `args` (no shell: paths are never parsed) with stdout and stderr to `out_path`; the exit
/// status, or 127 if it could not start.
int run_program(const std::vector<std::string>& args, const std::string& out_path) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  if (rc != 0 || ::waitpid(pid, &status, 0) < 0) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}


TrainConfig tiny(Variant v = Variant::kFull) { return test::tiny_config(v); }

std::vector<double> strip_timing(std::vector<double> row, const std::vector<std::string>& cols) {
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == "wall_s" || cols[i] == "steps_per_s" || cols[i].rfind("t_", 0) == 0) row[i] = 0;
  return row;
}

bool same_row(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

TEST(TrainerResume, BitIdenticalToUninterrupted) {
  // NOTE: this uses the fake env, whose state is serializable; the Bullet backend cannot restore
  // physics state, so a resumed g1 run restarts episodes (documented in docs/trainer.md).
  const std::string dir = test_dir("resume");
  const auto cfg = tiny();
  auto a = make_trainer(cfg);
  std::vector<double> last_a;
  for (int i = 0; i < 5; ++i) last_a = a->run_iteration();

  auto b = make_trainer(cfg);
  for (int i = 0; i < 2; ++i) (void)b->run_iteration();
  b->save_checkpoint(dir + "/ck.bin");
  const auto params_at_2 = b->flat_parameters();
  b.reset();
  auto c = make_trainer(cfg);
  EXPECT_NE(c->flat_parameters(), params_at_2);
  c->load_checkpoint(dir + "/ck.bin");
  EXPECT_EQ(c->iteration(), 2);
  EXPECT_EQ(c->flat_parameters(), params_at_2);
  std::vector<double> last_c;
  for (int i = 0; i < 3; ++i) last_c = c->run_iteration();
  EXPECT_EQ(a->flat_parameters(), c->flat_parameters());
  EXPECT_TRUE(same_row(strip_timing(last_a, a->log_columns()), strip_timing(last_c, c->log_columns())));
  EXPECT_EQ(a->env_steps(), c->env_steps());
}

TEST(TrainerLog, ColumnsAreTheLogFormatAndEachValueSitsUnderItsName) {
  // The header of train_log.csv is a file format (a resumed run appends to the same file): this is
  // the fake env's, column for column. The row is built by name in one place (log_row.cpp): the
  // values checked here against the trainer's own figures sit under their names.
  auto t = make_trainer(test::tiny_config());
  const auto& cols = t->log_columns();
  std::string header;
  for (std::size_t i = 0; i < cols.size(); ++i) header += (i ? "," : "") + cols[i];
  EXPECT_EQ(header,
            "iteration,env_steps,wall_s,steps_per_s,mean_return,mean_episode_length,mean_step_reward,mean_alpha,standing_upright_s,walk_cte,walk_speed_ratio,r_task,r_style,r_reg,d_frame_ref,d_frame_pol,d_frame_loss,d_frame_gp,d_frame_pol_gated,d_seq_ref,d_seq_pol,d_seq_loss,d_seq_gp,d_seq_pol_gated,d_gait_ref,d_gait_pol,d_gait_loss,d_gait_gp,d_gait_pol_gated,gate_frame,gate_seq,gate_gait,loss_policy,loss_value,entropy,kl,lr,action_std,tpp_success_rate,tpp_episodes,tpp_max_prob,tpp_mean_plasticity,blowups,nonfinite,t_sim,t_inference,t_ppo,t_disc,success_standing,success_prone,success_supine,success_side,success_clip,start_phase_min,assist_scale");
  const auto row = t->run_iteration();
  ASSERT_EQ(row.size(), cols.size());
  auto at = [&](const char* name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    return it == cols.end() ? std::nan("") : row[static_cast<std::size_t>(it - cols.begin())];
  };
  const auto timing = t->last_timing();
  EXPECT_EQ(at("iteration"), 1.0);
  EXPECT_EQ(at("env_steps"), 32.0);  // 4 envs × 8 steps
  EXPECT_EQ(at("wall_s"), timing.total);
  EXPECT_EQ(at("steps_per_s"), 32.0 / timing.total);
  EXPECT_EQ(at("t_sim"), timing.sim);
  EXPECT_EQ(at("t_inference"), timing.inference);
  EXPECT_EQ(at("t_ppo"), timing.ppo);
  EXPECT_EQ(at("t_disc"), timing.disc);
  EXPECT_EQ(at("nonfinite"), static_cast<double>(t->nonfinite_events()));
}

TEST(TrainerResume, AssistRearmAppliesOnceAndIsNotSaved) {
  const std::string dir = test_dir("rearm");
  auto cfg = tiny();
  cfg.assist.force = 100;
  cfg.assist.window = 1000;  // no decision during the test: the scale moves only by rearm
  auto a = make_trainer(cfg);
  const auto& cols = a->log_columns();
  const auto col = static_cast<std::size_t>(std::find(cols.begin(), cols.end(), "assist_scale") - cols.begin());
  ASSERT_LT(col, cols.size());
  EXPECT_DOUBLE_EQ(a->run_iteration()[col], 1.0);
  a->save_checkpoint(dir + "/ck.bin");
  auto rearmed = checkpoint_config(dir + "/ck.bin");
  EXPECT_EQ(rearmed.assist.rearm, 0.0);
  rearmed.assist.rearm = 0.25;
  auto b = make_trainer(rearmed);
  b->load_checkpoint(dir + "/ck.bin");
  EXPECT_EQ(b->config().assist.rearm, 0.0);  // cleared once applied
  EXPECT_DOUBLE_EQ(b->run_iteration()[col], 0.25);
  b->save_checkpoint(dir + "/ck2.bin");
  EXPECT_EQ(checkpoint_config(dir + "/ck2.bin").assist.rearm, 0.0);
  auto c = make_trainer(checkpoint_config(dir + "/ck2.bin"));  // a later resume keeps the saved scale
  c->load_checkpoint(dir + "/ck2.bin");
  EXPECT_DOUBLE_EQ(c->run_iteration()[col], 0.25);
}

TEST(TrainerSeams, IdentityGradientReducerIsBitIdenticalAndSeesEveryNetwork) {
  const auto cfg = tiny();
  auto a = make_trainer(cfg);
  auto b = make_trainer(cfg);
  std::vector<std::size_t> sizes;
  b->set_gradient_reducer([&sizes](float*, std::size_t n) { sizes.push_back(n); });
  for (int i = 0; i < 2; ++i) {
    (void)a->run_iteration();
    (void)b->run_iteration();
  }
  EXPECT_EQ(a->flat_parameters(), b->flat_parameters());
  // PPO: epochs × minibatches calls of the actor-critic's size; AMP: updates × 3 branches.
  const std::size_t ppo_calls = static_cast<std::size_t>(2 * cfg.ppo.epochs * cfg.ppo.minibatches);
  const std::size_t amp_calls = static_cast<std::size_t>(2 * cfg.amp.updates * 3);
  EXPECT_EQ(sizes.size(), ppo_calls + amp_calls);
}

TEST(TrainerSeams, ZeroingGradientReducerFreezesTheNetworks) {
  auto t = make_trainer(tiny());
  const auto before = t->flat_parameters();
  t->set_gradient_reducer([](float* g, std::size_t n) { std::fill(g, g + n, 0.0f); });
  (void)t->run_iteration();
  auto after = t->flat_parameters();
  // The trailing obs_dim entries are the normalizer mean, which the rollout updates.
  const std::size_t net = before.size() - static_cast<std::size_t>(t->env().obs_dim());
  EXPECT_TRUE(std::equal(before.begin(), before.begin() + static_cast<std::ptrdiff_t>(net), after.begin()));
  EXPECT_FALSE(std::equal(before.begin() + static_cast<std::ptrdiff_t>(net), before.end(), after.begin() + static_cast<std::ptrdiff_t>(net)));
}

TEST(TrainerSeams, ObserverSeesEveryControlStep) {
  const auto cfg = tiny();
  auto t = make_trainer(cfg);
  int train_steps = 0, eval_steps = 0;
  t->set_observer([&](const StepView& v) {
    ASSERT_NE(v.result, nullptr);
    EXPECT_EQ(v.result->num_envs, cfg.env.num_envs);
    for (int e = 0; e < v.result->num_envs; ++e) EXPECT_TRUE(std::isfinite(v.reward[e]));
    (v.training ? train_steps : eval_steps) += 1;
  });
  (void)t->run_iteration();
  EXPECT_EQ(train_steps, cfg.run.steps_per_env);
  (void)t->evaluate(1, 5);
  EXPECT_EQ(eval_steps, 10);  // one 0.2 s episode at 50 Hz
}

TEST(TrainerAids, AssistActsInTrainingAndNeverInEvaluation) {
  auto plain = tiny();
  auto aided = tiny();
  aided.assist.force = 200;  // the fake env lifts x by 0.002 F_z per step
  auto a = make_trainer(plain);
  auto b = make_trainer(aided);
  // evaluation of the same (initial) policy: identical with and without the aid configured
  const auto ea = a->evaluate(2, 11), eb = b->evaluate(2, 11);
  EXPECT_EQ(ea.mean_return, eb.mean_return);
  EXPECT_EQ(ea.mean_alpha, eb.mean_alpha);
  // training: the aided rollout differs (the pull lifts the fake robot)
  const auto ra = a->run_iteration(), rb = b->run_iteration();
  const auto& cols = a->log_columns();
  std::size_t c_alpha = 0, c_assist = 0;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (cols[i] == "mean_alpha") c_alpha = i;
    if (cols[i] == "assist_scale") c_assist = i;
  }
  EXPECT_GT(rb[c_alpha], ra[c_alpha]);
  EXPECT_EQ(ra[c_assist], 0.0);
  EXPECT_EQ(rb[c_assist], 1.0);
}

TEST(TrainerCheckpoint, LeanCheckpointOmitsTheReplayAndResumes) {
  const std::string dir = test_dir("lean");
  auto cfg = tiny();
  cfg.run.checkpoint_replay = false;
  auto a = make_trainer(cfg);
  for (int i = 0; i < 2; ++i) (void)a->run_iteration();
  a->save_checkpoint(dir + "/lean.bin");
  const auto s = read_checkpoint_file(dir + "/lean.bin");
  EXPECT_EQ(s.count("replay"), 0u);
  EXPECT_EQ(s.count("amp_history"), 0u);  // lean: the envs start new episodes on resume
  auto b = make_trainer(cfg);
  b->load_checkpoint(dir + "/lean.bin");
  EXPECT_EQ(b->flat_parameters(), a->flat_parameters());
  const auto row = b->run_iteration();  // the replay refills from this iteration's rollout
  EXPECT_EQ(b->iteration(), 3);
  EXPECT_TRUE(std::isfinite(row[0]));
}

TEST(TrainerResume, DifferentSeedDiffers) {
  auto cfg = tiny();
  auto a = make_trainer(cfg);
  cfg.run.seed = 2;
  auto b = make_trainer(cfg);
  (void)a->run_iteration();
  (void)b->run_iteration();
  EXPECT_NE(a->flat_parameters(), b->flat_parameters());
}

TEST(TrainerCheckpoint, MismatchAndDamageNameTheProblem) {
  const std::string dir = test_dir("mismatch");
  auto a = make_trainer(tiny());
  (void)a->run_iteration();
  a->save_checkpoint(dir + "/ck.bin");
  auto expect_msg = [&](const TrainConfig& cfg, const std::string& path, std::vector<std::string> frags) {
    auto t = make_trainer(cfg);
    try {
      t->load_checkpoint(path);
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      for (const auto& f : frags) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  };
  auto c1 = tiny();
  c1.policy.actor_hidden = {32, 16};
  expect_msg(c1, dir + "/ck.bin", {"ck.bin", "policy.actor_hidden", "16 16", "32 16"});
  auto c2 = tiny();
  c2.env.num_envs = 5;
  expect_msg(c2, dir + "/ck.bin", {"ck.bin", "num_envs", "4", "5"});
  auto c3 = tiny(Variant::kSingleScale);
  expect_msg(c3, dir + "/ck.bin", {"variant"});
  std::filesystem::copy_file(dir + "/ck.bin", dir + "/cut.bin");
  std::filesystem::resize_file(dir + "/cut.bin", std::filesystem::file_size(dir + "/cut.bin") / 2);
  expect_msg(tiny(), dir + "/cut.bin", {"cut.bin", "truncated"});
  // the original checkpoint still loads after all that
  auto ok = make_trainer(tiny());
  EXPECT_NO_THROW(ok->load_checkpoint(dir + "/ck.bin"));
}

/// The last log row, by column name, after three iterations of `t`.
std::map<std::string, double> row_after_three(Trainer& t) {
  std::vector<double> row;
  for (int i = 0; i < 3; ++i) row = t.run_iteration();
  const auto& cols = t.log_columns();
  std::map<std::string, double> m;
  for (std::size_t i = 0; i < cols.size(); ++i) m[cols[i]] = row[i];
  return m;
}

TEST(TrainerCurriculum, StandingFallResetCutsOnlyFallenStandingStarts) {
  // Fake env: a standing start (template -1) begins at h ≈ 0.26 m < 0.40 m (h_fall), i.e. already fallen,
  // so with standing_fall_reset every such episode is cut after its first step; template starts
  // (standing_fraction 0) and runs without the option keep the full 10-step episodes.
  auto run = [](double standing_fraction, bool reset) {
    TrainConfig c = tiny();
    c.env.standing_fraction = standing_fraction;
    c.env.standing_fall_reset = reset;
    return row_after_three(*make_trainer(c));
  };
  const auto cut = run(1.0, true);
  EXPECT_EQ(cut.at("mean_episode_length"), 1.0);
  EXPECT_EQ(cut.at("standing_upright_s"), 0.0);  // fallen at the first post-step state
  const auto uncut = run(1.0, false);
  EXPECT_EQ(uncut.at("mean_episode_length"), 10.0);
  EXPECT_EQ(uncut.at("standing_upright_s"), 0.0);
  const auto templates = run(0.0, true);
  EXPECT_EQ(templates.at("mean_episode_length"), 10.0);
  EXPECT_TRUE(std::isnan(templates.at("standing_upright_s")));
}

TEST(TrainerCurriculum, FallTerminationEndsFallenStandingStartsWithoutTheBootstrap) {
  // Fake env: a standing start begins at h ≈ 0.26 m < h_fall, i.e. already fallen. Under
  // env.fall_termination such an episode ends after its first step, as with standing_fall_reset,
  // but as a termination: no γ V(s_T) is added, so the networks learn differently. Template starts
  // (fallen, never stood) run their full 10 steps either way.
  auto run = [](double standing_fraction, bool terminate, bool cut) {
    TrainConfig c = tiny();
    c.env.standing_fraction = standing_fraction;
    c.env.fall_termination = terminate;
    c.env.standing_fall_reset = cut;
    auto t = make_trainer(c);
    const auto m = row_after_three(*t);
    return std::make_pair(m, t->policy_snapshot());
  };
  const auto [term, term_policy] = run(1.0, true, false);
  const auto [cut, cut_policy] = run(1.0, false, true);
  EXPECT_EQ(term.at("mean_episode_length"), 1.0);
  EXPECT_EQ(cut.at("mean_episode_length"), 1.0);
  EXPECT_NE(term_policy, cut_policy) << "a termination and a bootstrapped truncation must train differently";
  const auto [both, both_policy] = run(1.0, true, true);  // fall_termination takes precedence
  EXPECT_EQ(both_policy, term_policy);
  const auto [templates, tp] = run(0.0, true, false);
  EXPECT_EQ(templates.at("mean_episode_length"), 10.0);
}

TEST(TrainerVariants, AllRunAndLogFiniteCoreColumns) {
  for (Variant v : {Variant::kFull, Variant::kNoTcg, Variant::kNoTpp, Variant::kSingleScale, Variant::kHardGated}) {
    auto t = make_trainer(tiny(v));
    std::vector<double> row;
    for (int i = 0; i < 2; ++i) row = t->run_iteration();
    const auto& cols = t->log_columns();
    ASSERT_EQ(row.size(), cols.size());
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const bool unused_slot = v == Variant::kSingleScale && (cols[i].rfind("d_seq", 0) == 0 || cols[i].rfind("d_gait", 0) == 0);
      // NaN by design: no finished episode yet / no standing starts (standing_fraction 0) / no
      // finished episode of that start label yet (success_<label>) / no replayed window in the
      // branch's gate yet (d_<branch>_pol_gated: hard gating puts no weight on gait at α < 0.7).
      const bool gated = cols[i].size() > 10 && cols[i].compare(cols[i].size() - 10, 10, "_pol_gated") == 0;
      if (cols[i] == "tpp_success_rate" || cols[i] == "standing_upright_s" || cols[i].rfind("success_", 0) == 0 ||
          cols[i].rfind("walk_", 0) == 0 ||
          unused_slot || (gated && v == Variant::kHardGated))
        continue;
      EXPECT_TRUE(std::isfinite(row[i])) << variant_name(v) << " " << cols[i];
    }
    auto col = [&](const std::string& n) {
      for (std::size_t i = 0; i < cols.size(); ++i)
        if (cols[i] == n) return row[i];
      return std::nan("");
    };
    const double gsum = col("gate_frame") + col("gate_seq") + col("gate_gait");
    EXPECT_NEAR(gsum, 1.0, 1e-9) << variant_name(v);
    if (v == Variant::kSingleScale) {
      EXPECT_DOUBLE_EQ(col("gate_frame"), 1.0);
      EXPECT_TRUE(std::isnan(col("d_seq_loss")));
    }
  }
}

TEST(TrainerGuards, NonFiniteObservationAndBlowupAreContained) {
  // Build with a fake env we keep a handle to.
  auto cfg = tiny();
  auto env = std::make_unique<FakeEnv>(cfg.env.num_envs, 6, cfg.run.seed);
  FakeEnv* raw = env.get();
  Trainer t(cfg, std::move(env), std::make_unique<FakeReference>(6), std::make_unique<FakeReward>(cfg.env.num_envs, 1.0, 0));
  (void)t.run_iteration();
  const long before = t.nonfinite_events();
  const int resets_before = raw->reset_count();
  raw->poison_observation(2);
  raw->step(std::vector<float>(static_cast<std::size_t>(4 * 6), 0.f).data());  // poisoned obs now pending
  (void)t.run_iteration();
  EXPECT_GT(t.nonfinite_events(), before);
  EXPECT_GT(raw->reset_count(), resets_before);
  raw->poison_blowup(1);
  const auto row = t.run_iteration();
  EXPECT_GE(raw->total_blowups(), 1);
  for (float p : t.flat_parameters()) ASSERT_TRUE(std::isfinite(p));
  const auto& cols = t.log_columns();
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == "blowups") {
      EXPECT_GE(row[i], 1.0);
    }
}

TEST(TrainerExport, TorchScriptMatchesTrainerInCppAndPython) {
  const std::string dir = test_dir("export");
  auto t = make_trainer(tiny());
  for (int i = 0; i < 2; ++i) (void)t->run_iteration();
  t->save_checkpoint(dir + "/ck.bin");
  export_policy(dir + "/ck.bin", dir + "/out");
  ASSERT_TRUE(std::filesystem::exists(dir + "/out/policy.pt"));
  ASSERT_TRUE(std::filesystem::exists(dir + "/out/policy.json"));
  std::vector<float> obs(static_cast<std::size_t>(t->env().obs_dim()));
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = 0.3f * static_cast<float>(i) - 1.0f;
  obs[1] = 1e6f;  // exercises the clip
  const auto expect = t->act_deterministic(obs);
  const auto got = run_exported_policy(dir + "/out/policy.pt", obs);
  ASSERT_EQ(got.size(), expect.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expect[i], 1e-5) << i;
  std::ifstream js(dir + "/out/policy.json");
  std::stringstream ss;
  ss << js.rdbuf();
  EXPECT_NE(ss.str().find("\"obs_dim\""), std::string::npos);
  EXPECT_NE(ss.str().find("\"action_dim\""), std::string::npos);

  // Python (Debian python3-torch): skipped when absent.
  const std::string py = UNIRELO_PYTHON3;
  if (run_program({py, "-c", "import torch"}, "/dev/null") != 0) GTEST_SKIP() << "python3 torch not installed";
  std::ofstream script(dir + "/load.py");
  script << "import sys, torch\nm = torch.jit.load(sys.argv[1])\nx = torch.tensor([[";
  for (std::size_t i = 0; i < obs.size(); ++i) script << (i ? "," : "") << obs[i];
  script << "]], dtype=torch.float32)\nprint(' '.join('%.8g' % v for v in m(x)[0].tolist()))\n";
  script.close();
  const std::string out = dir + "/py.txt";
  ASSERT_EQ(run_program({py, dir + "/load.py", dir + "/out/policy.pt"}, out), 0);
  std::ifstream pin(out);
  for (std::size_t i = 0; i < expect.size(); ++i) {
    float v;
    ASSERT_TRUE(pin >> v);
    EXPECT_NEAR(v, expect[i], 1e-5) << i;
  }
}

TEST(TrainerLearning, TrainedBeatsUntrainedOnFakeTask) {
  auto cfg = tiny();
  cfg.env.num_envs = 16;
  cfg.env.episode_seconds = 0.5;
  cfg.run.steps_per_env = 16;
  cfg.policy.actor_hidden = {32, 32};
  cfg.policy.critic_hidden = {32, 32};
  cfg.policy.init_std = 0.5;
  cfg.ppo.lr = 1e-3;
  cfg.ppo.epochs = 4;
  cfg.ppo.minibatches = 4;
  auto t = make_trainer(cfg);
  const auto before = t->evaluate(1, 99);
  for (int i = 0; i < 40; ++i) (void)t->run_iteration();
  const auto after = t->evaluate(1, 99);
  EXPECT_GT(after.mean_return, before.mean_return + 0.5) << before.mean_return << " -> " << after.mean_return;
  EXPECT_GT(after.mean_alpha, before.mean_alpha) << before.mean_alpha << " -> " << after.mean_alpha;
}

TEST(TrainerApp, RunTrainingWritesLogCheckpointSummaryAndResumes) {
  const std::string dir = test_dir("app");
  auto cfg = tiny();
  cfg.run.iterations = 3;
  cfg.run.checkpoint_every = 2;
  cfg.run.eval_episodes = 1;
  ASSERT_EQ(run_training(cfg, dir, ""), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/checkpoint.bin"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  auto count_lines = [&] {
    std::ifstream f(dir + "/train_log.csv");
    int n = 0;
    std::string line;
    while (std::getline(f, line)) ++n;
    return n;
  };
  EXPECT_EQ(count_lines(), 4);  // header + 3
  auto cfg2 = checkpoint_config(dir + "/checkpoint.bin");
  cfg2.run.iterations = 5;
  ASSERT_EQ(run_training(cfg2, dir, dir + "/checkpoint.bin"), 0);
  EXPECT_EQ(count_lines(), 6);
}

TEST(TrainerApp, ResumeTruncatesTheLogRecordsTheChangesAndRemovesStaleTemps) {
  const std::string dir = test_dir("resume_log");
  auto cfg = tiny();
  cfg.run.iterations = 2;
  cfg.run.checkpoint_every = 2;
  cfg.run.log_every = 1;
  cfg.run.eval_episodes = 0;
  ASSERT_EQ(run_training(cfg, dir, ""), 0);
  const std::string log_at_2 = slurp(dir + "/train_log.csv");
  // what a run killed after iteration 4 (checkpoint still at 2) leaves: two more rows, a half row,
  // and the temp file of the write it was killed in
  {
    std::ofstream f(dir + "/train_log.csv", std::ios::app);
    f << "3,96,9.5\n4,128,12.5\n5,1";
  }
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  const std::string stale = dir + "/checkpoint.bin.tmp." + std::to_string(child);
  std::ofstream(stale) << "UNIRELOCpartial";  // the header of the write it was killed in
  auto cfg2 = checkpoint_config(dir + "/checkpoint.bin");
  cfg2.run.iterations = 4;
  cfg2.ppo.entropy_coef = 0.02;
  ASSERT_EQ(run_training(cfg2, dir, dir + "/checkpoint.bin"), 0);
  EXPECT_FALSE(std::filesystem::exists(stale));
  const std::string log = slurp(dir + "/train_log.csv");
  ASSERT_EQ(log.compare(0, log_at_2.size(), log_at_2), 0) << "rows up to the checkpoint are kept as they were";
  std::istringstream rows(log);
  std::string line;
  std::vector<std::string> iters;
  std::getline(rows, line);  // header
  while (std::getline(rows, line)) iters.push_back(line.substr(0, line.find(',')));
  EXPECT_EQ(iters, (std::vector<std::string>{"1", "2", "3", "4"}));
  EXPECT_EQ(log.find("3,96,9.5"), std::string::npos);  // the killed run's rows were dropped
  EXPECT_EQ(slurp(dir + "/resumes.txt"), "iteration 2 | checkpoint " + dir +
                                             "/checkpoint.bin | ppo.entropy_coef: 0.005 -> 0.02 | run.iterations: 2 -> 4\n");
}

TEST(TrainerCheckpoint, ResumeOnAnotherTerrainSetKeepsTheNetworksAndRestartsTheSampler) {
  const std::string dir = test_dir("resume_terrains");
  auto flat = tiny();
  flat.env.terrains = {"flat"};
  auto a = make_trainer(flat);
  for (int i = 0; i < 2; ++i) (void)a->run_iteration();
  a->save_checkpoint(dir + "/flat.bin");
  auto all = tiny();  // the four terrains
  ASSERT_EQ(all.env.terrains.size(), 4u);
  auto b = make_trainer(all);
  ASSERT_NO_THROW(b->load_checkpoint(dir + "/flat.bin"));
  EXPECT_EQ(b->iteration(), 2);
  EXPECT_TRUE(b->policy_snapshot() == a->policy_snapshot()) << "the actor comes back exactly";
  const auto row = b->run_iteration();  // and trains on
  EXPECT_EQ(b->iteration(), 3);
  EXPECT_EQ(row.size(), b->log_columns().size());
  b->save_checkpoint(dir + "/all.bin");
  auto c = make_trainer(flat);  // and back to one terrain
  ASSERT_NO_THROW(c->load_checkpoint(dir + "/all.bin"));
  EXPECT_TRUE(c->policy_snapshot() == b->policy_snapshot());
  // Other shape changes are still errors naming the dimension.
  auto wide = flat;
  wide.policy.actor_hidden = {32, 16};
  auto d = make_trainer(wide);
  try {
    d->load_checkpoint(dir + "/flat.bin");
    ADD_FAILURE() << "a different network loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("actor_hidden"), std::string::npos) << e.what();
  }
}

TEST(TrainerCheckpoint, ResumeTakesTheConfigsFixedLearningRate) {
  const std::string dir = test_dir("resume_lr");
  auto cfg = tiny();
  cfg.ppo.schedule = "fixed";
  cfg.ppo.lr = 3e-4;
  auto a = make_trainer(cfg);
  (void)a->run_iteration();
  a->save_checkpoint(dir + "/ck.bin");
  auto lr_of = [](Trainer& t) {
    const auto row = t.run_iteration();
    const auto& cols = t.log_columns();
    const auto it = std::find(cols.begin(), cols.end(), "lr");
    EXPECT_NE(it, cols.end());
    return row[static_cast<std::size_t>(it - cols.begin())];
  };
  auto same = make_trainer(cfg);
  same->load_checkpoint(dir + "/ck.bin");
  EXPECT_DOUBLE_EQ(lr_of(*same), 3e-4);
  cfg.ppo.lr = 1e-4;  // resume --set ppo.lr=1e-4
  auto lower = make_trainer(cfg);
  lower->load_checkpoint(dir + "/ck.bin");
  EXPECT_DOUBLE_EQ(lr_of(*lower), 1e-4);
}

TEST(TrainerApp, ResumeWithNewLogColumnsKeepsOldValuesByName) {
  const std::string dir = test_dir("resume_columns");
  const std::string csv = dir + "/train_log.csv";
  std::ofstream(csv) << "iteration,wall_s,success_clip,x\n10,5.5,0.25,7\n20,11,0.5,8\n30,16.5,0.75,9\n";
  // the resumed run drops column x, adds success_clip_low and reorders; the checkpoint is at 20
  const double wall = truncate_log_to_iteration(csv, 20, {"iteration", "success_clip", "success_clip_low", "wall_s"});
  EXPECT_DOUBLE_EQ(wall, 11.0);
  EXPECT_EQ(slurp(csv), "iteration,success_clip,success_clip_low,wall_s\n10,0.25,,5.5\n20,0.5,,11\n");
  // the same header again changes nothing, and a short row is padded, not misread
  std::ofstream(csv, std::ios::app) << "21,0.6\n";
  EXPECT_DOUBLE_EQ(truncate_log_to_iteration(csv, 21, {"iteration", "success_clip", "success_clip_low", "wall_s"}), 11.0);
  EXPECT_EQ(slurp(csv), "iteration,success_clip,success_clip_low,wall_s\n10,0.25,,5.5\n20,0.5,,11\n21,0.6\n");
  EXPECT_DOUBLE_EQ(truncate_log_to_iteration(csv, 21, {"iteration", "wall_s"}), 11.0);
  EXPECT_EQ(slurp(csv), "iteration,wall_s\n10,5.5\n20,11\n21,\n");
}

TEST(TrainerCheckpoint, IdenticalRunsWriteIdenticalBytes) {
  const std::string a = test_dir("det_a"), b = test_dir("det_b");
  for (const auto& d : {a, b}) {
    auto t = make_trainer(tiny());
    for (int i = 0; i < 3; ++i) (void)t->run_iteration();
    t->save_checkpoint(d + "/ck.bin");
  }
  const auto sa = read_checkpoint_file(a + "/ck.bin"), sb = read_checkpoint_file(b + "/ck.bin");
  for (const auto& [name, bytes] : sa) EXPECT_TRUE(sb.at(name) == bytes) << "section '" << name << "' differs";
  EXPECT_TRUE(slurp(a + "/ck.bin") == slurp(b + "/ck.bin"));
  // and a resumed trainer writes back the very bytes it loaded
  auto c = make_trainer(tiny());
  c->load_checkpoint(a + "/ck.bin");
  c->save_checkpoint(b + "/again.bin");
  EXPECT_TRUE(slurp(a + "/ck.bin") == slurp(b + "/again.bin"));
}

TEST(TrainerCheckpoint, StateValuesAreRangeCheckedWithTheValue) {
  const std::string dir = test_dir("state_range");
  auto t = make_trainer(tiny());
  (void)t->run_iteration();
  t->save_checkpoint(dir + "/ck.bin");
  const Sections good = read_checkpoint_file(dir + "/ck.bin");
  auto with = [&](const std::string& name, const std::string& bytes) {
    Sections s = good;
    s[name] = bytes;
    write_checkpoint_file(dir + "/bad.bin", s);
    return error_of([&] { make_trainer(tiny())->load_checkpoint(dir + "/bad.bin"); });
  };
  std::string state = good.at("state");
  const int negative = -5;
  std::memcpy(&state[4], &negative, sizeof negative);  // after the layout tag: the iteration
  EXPECT_EQ(with("state", state), "checkpoint " + dir + "/bad.bin section 'state': malformed (iteration -5 outside "
                                  "[0, 100000000] at byte 8)");
  ByteWriter norm;
  norm.pod(100.0);
  std::vector<double> mean(static_cast<std::size_t>(t->env().obs_dim()), 0.0), m2(mean.size(), 1.0);
  mean[3] = std::nan("");
  norm.vec(mean);
  norm.vec(m2);
  EXPECT_EQ(with("obs_norm", norm.take()),
            "checkpoint " + dir + "/bad.bin section 'obs_norm': malformed (normalizer entry 3 not finite (mean nan, m2 "
            "1.000000) at byte " + std::to_string(8 + 2 * (8 + 8 * mean.size())) + ")");
}

TEST(TrainerCheckpoint, OlderStateLayoutWithAWallClockStillLoads) {
  const std::string dir = test_dir("layout1");
  auto t = make_trainer(tiny());
  for (int i = 0; i < 2; ++i) (void)t->run_iteration();
  t->save_checkpoint(dir + "/ck.bin");
  Sections s = read_checkpoint_file(dir + "/ck.bin");
  // layout 2: tag(int -2) iter(int) steps(int64) ...; layout 1: iter(int) steps(int64) wall(double) ...
  const std::string v2 = s.at("state");
  int tag = 0;
  std::memcpy(&tag, v2.data(), sizeof tag);
  ASSERT_EQ(tag, -2);
  const double wall = 123.5;
  s["state"] = v2.substr(4, 12) + std::string(reinterpret_cast<const char*>(&wall), sizeof wall) + v2.substr(16);
  write_checkpoint_file(dir + "/old.bin", s);
  auto u = make_trainer(tiny());
  u->load_checkpoint(dir + "/old.bin");
  EXPECT_EQ(u->iteration(), 2);
  EXPECT_EQ(u->env_steps(), t->env_steps());
  EXPECT_EQ(u->flat_parameters(), t->flat_parameters());
}

TEST(TrainerGuards, BlownUpStepEarnsNoRewardFromTheResetPose) {
  auto cfg = tiny();
  auto env = std::make_unique<FakeEnv>(cfg.env.num_envs, 6, cfg.run.seed);
  FakeEnv* raw = env.get();
  Trainer t(cfg, std::move(env), std::make_unique<FakeReference>(6), std::make_unique<FakeReward>(cfg.env.num_envs, 1.0, 0));
  int blown = 0, rewarded_elsewhere = 0;
  t.set_observer([&](const StepView& v) {
    for (int e = 0; e < cfg.env.num_envs; ++e) {
      if (v.result->blew_up[static_cast<std::size_t>(e)]) {
        ++blown;
        EXPECT_EQ(v.reward[e], 0.0) << "env " << e;
        EXPECT_EQ(v.alpha[e], 0.0) << "env " << e;
      } else if (v.reward[e] != 0.0) {
        ++rewarded_elsewhere;
      }
    }
  });
  for (int k = 0; k < 3; ++k) {
    raw->poison_blowup(k % cfg.env.num_envs);
    (void)t.run_iteration();
  }
  EXPECT_GE(blown, 3);
  EXPECT_GT(rewarded_elsewhere, 0);  // the fake reward is not zero anyway: the check above can fail
}

TEST(TrainerExport, SidecarCarriesTheChecksumOfThePolicyFile) {
  const std::string dir = test_dir("export_sum");
  auto t = make_trainer(tiny());
  (void)t->run_iteration();
  t->save_checkpoint(dir + "/ck.bin");
  export_policy(dir + "/ck.bin", dir + "/out");
  const std::string pt = slurp(dir + "/out/policy.pt");
  char hex[19];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(pt.data(), pt.size())));
  const std::string js = slurp(dir + "/out/policy.json");
  EXPECT_NE(js.find("\"policy_fnv1a64\": \"" + std::string(hex) + "\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"policy_bytes\": " + std::to_string(pt.size())), std::string::npos) << js;
}

// --- issue 22: lean checkpoints, NaN refused at load, replay capacity, terrain names, summary ---------

/// What `f` wrote to stderr (fd 2 redirected to a file meanwhile).
std::string stderr_of(const std::function<void()>& f) {
  const std::string path = test_dir("stderr") + "/err.txt";
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, 2);
  ::close(fd);
  try {
    f();
  } catch (...) {
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
    throw;
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  return slurp(path);
}

/// A torch::nn archive (a checkpoint's network section) with the first value of its first tensor
/// whose name contains `name` replaced by `v`.
std::string poison_archive(const std::string& bytes, float v, const std::string& name = "") {
  std::istringstream in(bytes);
  torch::jit::Module m = torch::jit::load(in);
  torch::NoGradGuard no_grad;
  bool done = false;
  for (const auto& p : m.named_parameters(true)) {
    if (done || p.name.find(name) == std::string::npos) continue;
    p.value.view(-1)[0] = v;
    done = true;
  }
  if (!done) throw std::runtime_error("poison_archive: no tensor named like " + name);
  std::ostringstream out;
  m.save(out);
  return out.str();
}

TEST(TrainerCheckpoint, LeanCheckpointKeepsOneActorNoHistoryAndTheOptimizerInItsOwnFile) {
  const std::string dir = test_dir("lean_layout");
  auto cfg = tiny();
  cfg.run.checkpoint_replay = false;
  auto a = make_trainer(cfg);
  for (int i = 0; i < 2; ++i) (void)a->run_iteration();
  a->save_checkpoint(dir + "/checkpoint.bin");
  const auto s = read_checkpoint_file(dir + "/checkpoint.bin");
  for (const char* gone : {"policy", "amp_history", "optimizer", "disc_optimizer0", "disc_optimizer1", "disc_optimizer2",
                           "replay"})
    EXPECT_EQ(s.count(gone), 0u) << gone;
  EXPECT_EQ(optimizer_file_path(dir + "/checkpoint.bin"), dir + "/checkpoint.optimizer.bin");
  const auto opt = read_checkpoint_file(dir + "/checkpoint.optimizer.bin");
  for (const char* here : {"optimizer", "disc_optimizer0", "disc_optimizer1", "disc_optimizer2", "for_checkpoint"})
    EXPECT_EQ(opt.count(here), 1u) << here;
  // resumed with the optimizer file: the same next update as a second resume (Adam state restored);
  // without it: a note, and Adam starts from zero (another update)
  auto b1 = make_trainer(cfg), b2 = make_trainer(cfg), b3 = make_trainer(cfg);
  b1->load_checkpoint(dir + "/checkpoint.bin");
  b2->load_checkpoint(dir + "/checkpoint.bin");
  EXPECT_EQ(b1->flat_parameters(), a->flat_parameters());
  std::filesystem::rename(dir + "/checkpoint.optimizer.bin", dir + "/elsewhere.bin");
  const std::string note = stderr_of([&] { b3->load_checkpoint(dir + "/checkpoint.bin"); });
  EXPECT_NE(note.find("[unirelo] note: " + dir + "/checkpoint.bin: there is no " + dir +
                      "/checkpoint.optimizer.bin, so the Adam moments start from zero"),
            std::string::npos)
      << note;
  EXPECT_EQ(b3->flat_parameters(), a->flat_parameters());
  (void)b1->run_iteration();
  (void)b2->run_iteration();
  (void)b3->run_iteration();
  EXPECT_EQ(b1->flat_parameters(), b2->flat_parameters());
  EXPECT_NE(b1->flat_parameters(), b3->flat_parameters());
  // an optimizer file of another save is not used
  std::filesystem::rename(dir + "/elsewhere.bin", dir + "/checkpoint.optimizer.bin");
  b1->save_checkpoint(dir + "/later.bin");
  std::filesystem::copy_file(dir + "/checkpoint.optimizer.bin", dir + "/later.optimizer.bin",
                             std::filesystem::copy_options::overwrite_existing);
  auto b4 = make_trainer(cfg);
  const std::string other = stderr_of([&] { b4->load_checkpoint(dir + "/later.bin"); });
  EXPECT_NE(other.find(dir + "/later.optimizer.bin belongs to another save of the checkpoint"), std::string::npos)
      << other;
}

TEST(TrainerCheckpoint, OldLayoutWithTheDuplicateActorStillLoadsAndExportsTheSame) {
  const std::string dir = test_dir("old_layout");
  // The shipped checkpoint (old layout: 'policy', 'amp_history', optimizer inside, older FNV basis)
  // exports; the same networks in the lean layout export the same actor.
  const std::string shipped = std::string(UNIRELO_SOURCE_DIR) + "/examples/policies/g1_getup_flat/run/checkpoint.bin";
  Sections s = read_checkpoint_file(shipped);
  ASSERT_EQ(s.count("policy"), 1u);
  ASSERT_NO_THROW(export_policy(shipped, dir + "/old"));
  for (const char* k : {"policy", "amp_history", "optimizer", "disc_optimizer0", "disc_optimizer1", "disc_optimizer2"})
    s.erase(k);
  write_checkpoint_file(dir + "/lean.bin", s);
  ASSERT_NO_THROW(export_policy(dir + "/lean.bin", dir + "/lean"));
  std::vector<float> obs(480);
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = std::sin(0.37f * static_cast<float>(i));
  EXPECT_EQ(run_exported_policy(dir + "/old/policy.pt", obs), run_exported_policy(dir + "/lean/policy.pt", obs));
  EXPECT_LE(std::filesystem::file_size(dir + "/lean.bin"), std::uintmax_t(4) << 20);
  // a fake-env checkpoint in the old layout (with the old 'policy' section) resumes
  auto cfg = tiny();
  auto a = make_trainer(cfg);
  (void)a->run_iteration();
  a->save_checkpoint(dir + "/full.bin");
  Sections f = read_checkpoint_file(dir + "/full.bin");
  f["policy"] = "the actor again, as older checkpoints stored it";
  write_checkpoint_file(dir + "/full_old.bin", f);
  auto b = make_trainer(cfg);
  ASSERT_NO_THROW(b->load_checkpoint(dir + "/full_old.bin"));
  EXPECT_EQ(b->flat_parameters(), a->flat_parameters());
}

TEST(TrainerCheckpoint, NonFiniteNetworksAreRefusedByResumeAndExport) {
  const std::string dir = test_dir("nan_nets");
  auto cfg = tiny();
  cfg.run.checkpoint_replay = false;
  auto a = make_trainer(cfg);
  (void)a->run_iteration();
  a->save_checkpoint(dir + "/ok.bin");
  const Sections good = read_checkpoint_file(dir + "/ok.bin");
  for (const char* sec : {"actor_critic", "disc1"}) {
    Sections bad = good;
    bad[sec] = poison_archive(bad[sec], std::numeric_limits<float>::quiet_NaN(),
                              std::string(sec) == "actor_critic" ? "actor.l0.weight" : "");
    const std::string path = dir + "/" + sec + ".bin";
    write_checkpoint_file(path, bad);
    auto b = make_trainer(cfg);
    const std::string msg = error_of([&] { b->load_checkpoint(path); });
    if (std::string(sec) == "actor_critic")
      EXPECT_NE(msg.find("checkpoint " + path + ": section 'actor_critic': parameter 'actor.l0.weight' holds 1 "
                         "non-finite value(s) (NaN or inf) of"),
                std::string::npos)
          << msg;
    else
      EXPECT_NE(msg.find("checkpoint " + path + ": section 'disc*': the discriminator parameters holds 1 non-finite"),
                std::string::npos)
          << msg;
  }
  Sections inf = good;
  inf["actor_critic"] = poison_archive(inf["actor_critic"], std::numeric_limits<float>::infinity(), "actor.l0.weight");
  write_checkpoint_file(dir + "/inf.bin", inf);
  const std::string exp = error_of([&] { export_policy(dir + "/inf.bin", dir + "/out"); });
  EXPECT_EQ(exp.rfind("checkpoint " + dir + "/inf.bin section 'actor_critic': actor layer 0 weight holds 1 non-finite "
                      "value(s) (NaN or inf) of ", 0), 0u) << exp;
  EXPECT_NE(exp.find("; nothing exported"), std::string::npos) << exp;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/policy.pt"));
}

TEST(TrainerCheckpoint, DamagedReplayCapacityIsAnErrorAndAnotherCapacityIsNoted) {
  const std::string dir = test_dir("replay_cap");
  auto cfg = tiny();  // full checkpoint: with the replay buffer
  auto a = make_trainer(cfg);
  (void)a->run_iteration();
  a->save_checkpoint(dir + "/ck.bin");
  Sections s = read_checkpoint_file(dir + "/ck.bin");
  ASSERT_EQ(s.count("replay"), 1u);
  int cap = 0;
  std::memcpy(&cap, s["replay"].data(), sizeof cap);
  ASSERT_EQ(cap, 64);
  const int damaged = 65;
  std::memcpy(s["replay"].data(), &damaged, sizeof damaged);
  write_checkpoint_file(dir + "/damaged.bin", s);
  auto b = make_trainer(cfg);
  const std::string msg = error_of([&] { b->load_checkpoint(dir + "/damaged.bin"); });
  EXPECT_NE(msg.find("checkpoint " + dir + "/damaged.bin section 'replay': malformed (capacity field 65 does not match "
                     "the "),
            std::string::npos)
      << msg;
  // a run with another (honest) capacity: the buffer is dropped with a note, not silently
  auto other = cfg;
  other.amp.replay_capacity = 32;
  Sections t = read_checkpoint_file(dir + "/ck.bin");
  t["config"] = to_yaml(other);
  write_checkpoint_file(dir + "/other.bin", t);
  auto c = make_trainer(other);
  const std::string note = stderr_of([&] { c->load_checkpoint(dir + "/other.bin"); });
  EXPECT_NE(note.find("its replay buffer holds 64 windows, this run's holds 32: the replay buffer starts empty"),
            std::string::npos)
      << note;
}

TEST(TrainerCheckpoint, ResumeOntoAnotherTerrainOfTheSameCountRestartsTheSampler) {
  const std::string dir = test_dir("terrain_names");
  auto flat = tiny();
  flat.env.terrains = {"flat"};
  auto a = make_trainer(flat);
  for (int i = 0; i < 2; ++i) (void)a->run_iteration();
  a->save_checkpoint(dir + "/flat.bin");
  auto gravel = flat;
  gravel.env.terrains = {"gravel"};
  auto b = make_trainer(gravel);
  const std::string note = stderr_of([&] { b->load_checkpoint(dir + "/flat.bin"); });
  EXPECT_NE(note.find("the checkpoint was trained on terrains [flat], this run has [gravel]: the TPP sampler starts "
                      "afresh"),
            std::string::npos)
      << note;
  b->save_checkpoint(dir + "/gravel.bin");
  // the sampler's statistics were not carried over: a fresh gravel trainer's sampler, not the flat one's
  // (the section's sampler text ends at "end\n"; the curriculum state and the episode lengths after it
  // are the run's, and carry over)
  auto fresh = make_trainer(gravel);
  fresh->save_checkpoint(dir + "/fresh.bin");
  auto sampler_of = [&](const std::string& file) {
    const std::string s = read_checkpoint_file(dir + file).at("start");
    const auto end = s.find("end\n");
    EXPECT_NE(end, std::string::npos) << file;
    return s.substr(0, end + 4);
  };
  EXPECT_EQ(sampler_of("/gravel.bin"), sampler_of("/fresh.bin"));
  EXPECT_NE(sampler_of("/flat.bin"), sampler_of("/fresh.bin"));
  // the same terrain set: no note
  auto c = make_trainer(flat);
  EXPECT_EQ(stderr_of([&] { c->load_checkpoint(dir + "/flat.bin"); }).find("TPP sampler"), std::string::npos);
}

TEST(TrainerApp, SummaryHeadlinesFallenStartsAndResumeIntoANewDirectoryComparesWithTheUntrainedPolicy) {
  const std::string dir = test_dir("summary"), next = test_dir("summary_next");
  auto cfg = tiny();
  cfg.run.iterations = 2;
  cfg.run.checkpoint_every = 2;
  cfg.run.eval_episodes = 1;
  cfg.env.standing_fraction = 0.5;
  ASSERT_EQ(run_training(cfg, dir, ""), 0);
  auto summary = nlohmann::json::parse(slurp(dir + "/summary.json"));
  const auto& t = summary.at("trained");
  int fallen = 0, fallen_ok = 0, standing = 0, standing_ok = 0;
  for (const auto& [label, c] : t.at("success_by_start").items()) {
    (label == "standing" ? standing : fallen) += c.at("episodes").get<int>();
    (label == "standing" ? standing_ok : fallen_ok) += c.at("successes").get<int>();
  }
  ASSERT_GT(fallen, 0);
  EXPECT_EQ(t.at("success_by_start_kind").at("fallen").at("episodes").get<int>(), fallen);
  EXPECT_EQ(t.at("success_by_start_kind").at("fallen").at("successes").get<int>(), fallen_ok);
  EXPECT_EQ(t.at("success_by_start_kind").at("standing").at("episodes").get<int>(), standing);
  EXPECT_EQ(t.at("success_by_start_kind").at("standing").at("successes").get<int>(), standing_ok);
  EXPECT_DOUBLE_EQ(t.at("getup_success_rate").get<double>(), static_cast<double>(fallen_ok) / fallen);
  EXPECT_DOUBLE_EQ(t.at("success_rate").get<double>(), static_cast<double>(fallen_ok + standing_ok) / (fallen + standing));
  // resume --out NEWDIR: the untrained policy beside the checkpoint is found and evaluated
  auto cfg2 = checkpoint_config(dir + "/checkpoint.bin");
  cfg2.run.iterations = 3;
  ASSERT_EQ(run_training(cfg2, next, dir + "/checkpoint.bin"), 0);
  const auto s2 = nlohmann::json::parse(slurp(next + "/summary.json"));
  ASSERT_TRUE(s2.contains("untrained"));
  EXPECT_TRUE(s2.at("untrained").is_object());
  EXPECT_TRUE(std::isfinite(s2.at("untrained").at("mean_return").get<double>()));
  EXPECT_TRUE(s2.at("return_improvement").is_number());
}

}  // namespace
