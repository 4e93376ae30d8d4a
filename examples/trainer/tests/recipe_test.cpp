// recipe_test.cpp — the config's schedule: parsing and its errors, config_at, and stages entered by
// run_training (logged, checkpointed, and re-derived on resume, bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.hpp"
#include "trainer/app.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/config.hpp"

namespace trainer {
namespace {

using test::error_of;
using test::fresh_dir;
using test::tiny_config;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

constexpr const char* kRecipe = R"(ppo:
  lr: 3.0e-4
schedule:
  - at: 1000
    set: {ppo.lr: 1.0e-4, env.terrains: [flat, gravel]}
  - at: 5000
    set: {ppo.lr: 5.0e-5, reward.rise_form: product}
)";

TEST(Recipe, ScheduleAppliesEveryEntryUpToTheStepCountInOrder) {
  const TrainConfig c = parse_config(kRecipe, "r.yaml");
  ASSERT_EQ(c.schedule.size(), 2u);
  EXPECT_EQ(c.schedule[0].at_steps, 1000);
  EXPECT_EQ(c.ppo.lr, 3e-4);  // the base is not staged
  EXPECT_EQ(config_at(c, 999).ppo.lr, 3e-4);
  const TrainConfig s1 = config_at(c, 1000);
  EXPECT_EQ(s1.ppo.lr, 1e-4);
  EXPECT_EQ(s1.env.terrains, (std::vector<std::string>{"flat", "gravel"}));
  EXPECT_EQ(s1.reward.rise_form, "sum");
  const TrainConfig s2 = config_at(c, 123456);
  EXPECT_EQ(s2.ppo.lr, 5e-5);
  EXPECT_EQ(s2.reward.rise_form, "product");
  EXPECT_EQ(s2.env.terrains, (std::vector<std::string>{"flat", "gravel"}));  // kept from entry 1
  // idempotent: a checkpoint's staged config re-staged at the same count is unchanged
  EXPECT_EQ(to_yaml(config_at(s2, 123456)), to_yaml(s2));
  EXPECT_EQ(to_yaml(config_at(s1, 1000)), to_yaml(s1));
}

TEST(Recipe, ScheduleRoundTripsThroughToYaml) {
  const TrainConfig c = parse_config(kRecipe, "r.yaml");
  const std::string y = to_yaml(c);
  EXPECT_NE(y.find("schedule: [{at: 1000, set: {ppo.lr: 1.0e-4, env.terrains: [flat, gravel]}}"), std::string::npos) << y;
  const TrainConfig back = parse_config(y, "back.yaml");
  EXPECT_EQ(to_yaml(back), y);
  EXPECT_EQ(to_yaml(config_at(back, 5000)), to_yaml(config_at(c, 5000)));
}

TEST(Recipe, BadEntriesAreRefusedAtLoadWithTheirLine) {
  auto err = [](const std::string& text) { return error_of([&] { (void)parse_config(text, "r.yaml"); }); };
  EXPECT_EQ(err("schedule:\n  - at: 10\n    set: {ppo.lrr: 1}\n"),
            "r.yaml:3: key 'schedule.set': unknown key 'ppo.lrr' (value '1')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    set: {ppo.lr: 5}\n"),
            "r.yaml: schedule entry 1 (at 10 env steps): key 'ppo.lr': out of range [1e-08, 1] (value '5')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    set: {ppo.lr: 1.0e-4}\n  - at: 5\n    set: {ppo.lr: 1.0e-5}\n"),
            "r.yaml:4: key 'schedule.at': entries must be in order of env steps (value '5' after 10)");
  EXPECT_EQ(err("schedule:\n  - at: -3\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:2: key 'schedule.at': must be a whole number of env steps in [0, 1e15] (value '-3')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n"), "r.yaml:2: key 'schedule': an entry needs both 'at' and 'set' (value '{at: 10}')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    when: 3\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:2: key 'schedule': unknown entry field 'when' (an entry has 'at' and 'set', and a gated one "
            "'until' and 'wait_max')");
  EXPECT_EQ(err("schedule: 3\n"),
            "r.yaml:1: key 'schedule': expected a list of {at: <env steps>, set: {key: value}} (value '3')");
  // the gait clock sizes the observation: no stage can switch it, and its rewards need it
  EXPECT_EQ(err("schedule:\n  - at: 10\n    set: {env.gait_clock: true}\n"),
            "r.yaml:3: key 'schedule.set': key 'env.gait_clock' cannot change during a run: it changes the observation "
            "size (value 'true')");
  EXPECT_EQ(err("env:\n  backend: fake\n  gait_clock: true\n"),
            "r.yaml: key 'env.gait_clock': the fake backend has no gait clock (value 'true'; use env.backend bullet or "
            "mujoco)");
  EXPECT_EQ(err("reward:\n  gait_contact: 0.5\n"),
            "r.yaml: key 'reward.gait_contact': reads the gait clock's phase, but env.gait_clock is false (value '0.5')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    set: {reward.swing_height: 10}\n"),
            "r.yaml: schedule entry 1 (at 10 env steps): key 'reward.swing_height': reads the gait clock's phase, but "
            "env.gait_clock is false (value '10')");
  EXPECT_EQ(err("reward:\n  gait_joint_ref: 4\n"),
            "r.yaml: key 'reward.gait_joint_ref': reads the gait clock's phase, but env.gait_clock is false (value '4')");
  EXPECT_EQ(err("reward:\n  gait_joint_amp: 1.5\n"), "r.yaml:2: key 'reward.gait_joint_amp': out of range [0, 1] (value '1.5')");
  // a stage that breaks a cross-field rule fails at load too
  EXPECT_EQ(err("schedule:\n  - at: 10\n    set: {start.demote: 0.9}\n"),
            "r.yaml: schedule entry 1 (at 10 env steps): key 'start.demote': must be below start.promote (value '0.9', "
            "promote 0.8)");
  EXPECT_EQ(err("assist:\n  force: 300\n  promote: 0.5\n  demote: 0.5\n"),
            "r.yaml: key 'assist.demote': must be below assist.promote (value '0.5', promote 0.5)");
  EXPECT_EQ(err("assist:\n  demote: 1.5\n"), "r.yaml:2: key 'assist.demote': out of range [0, 1] (value '1.5')");
}

// A gated entry: `until` (log column → least value) with `wait_max`, both or neither; round-trips.
TEST(Recipe, GatedEntriesParseRoundTripAndAreRefusedWhenIncomplete) {
  const TrainConfig c = parse_config(
      "schedule:\n  - at: 100\n    until: {success_prone: 0.5, success_side: 0.4}\n    wait_max: 1000\n    set: {ppo.lr: 1.0e-4}\n"
      "  - at: 200\n    set: {ppo.lr: 5.0e-5}\n",
      "g.yaml");
  ASSERT_EQ(c.schedule.size(), 2u);
  EXPECT_EQ(c.schedule[0].until, (std::vector<std::pair<std::string, double>>{{"success_prone", 0.5}, {"success_side", 0.4}}));
  EXPECT_EQ(c.schedule[0].wait_max, 1000);
  EXPECT_TRUE(c.schedule[1].until.empty());
  const std::string y = to_yaml(c);
  EXPECT_NE(y.find("{at: 100, set: {ppo.lr: 1.0e-4}, until: {success_prone: 0.5, success_side: 0.4}, wait_max: 1000}"),
            std::string::npos) << y;
  EXPECT_EQ(to_yaml(parse_config(y, "back.yaml")), y);
  auto err = [](const std::string& text) { return error_of([&] { (void)parse_config(text, "r.yaml"); }); };
  EXPECT_EQ(err("schedule:\n  - at: 10\n    until: {success_prone: 0.5}\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:2: key 'schedule.wait_max': a gated entry needs both 'until' and 'wait_max' (value '{at: 10, until: "
            "{success_prone: 0.5}, set: {ppo.lr: 1.0e-4}}')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    wait_max: 5\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:2: key 'schedule.until': a gated entry needs both 'until' and 'wait_max' (value '{at: 10, wait_max: 5, "
            "set: {ppo.lr: 1.0e-4}}')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    until: {success_prone: high}\n    wait_max: 5\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:3: key 'schedule.until': column 'success_prone': wrong type (value 'high')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    until: [success_prone]\n    wait_max: 5\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:2: key 'schedule.until': expected a non-empty mapping of log columns to least values (value "
            "'[success_prone]')");
  EXPECT_EQ(err("schedule:\n  - at: 10\n    until: {a: 1}\n    wait_max: 0\n    set: {ppo.lr: 1.0e-4}\n"),
            "r.yaml:2: key 'schedule.wait_max': must be a whole number of env steps in [1, 1e15] (value '0')");
}

// The schedule's clock by hand: columns {a, b}; a gate at 100 on a ≥ 0.5 and b ≥ 1 (wait_max 150),
// then a plain entry at 150. Rows arrive every 40 env steps.
TEST(Recipe, TheClockStandsAtAClosedGateAndLaterMarksMoveByTheWait) {
  const TrainConfig c = parse_config(
      "schedule:\n  - at: 100\n    until: {a: 0.5, b: 1}\n    wait_max: 150\n    set: {ppo.lr: 1.0e-4}\n"
      "  - at: 150\n    set: {ppo.entropy_coef: 0.02}\n",
      "g.yaml");
  const std::vector<std::string> cols{"a", "b"};
  ScheduleClock k;
  EXPECT_EQ(step_schedule_clock(c, k, 80, cols, {0.9, 2.0}), "");  // before the mark: nothing, even if met
  EXPECT_EQ(k.delay, 0);
  EXPECT_EQ(step_schedule_clock(c, k, 120, cols, {0.4, 2.0}), "");  // a < 0.5: held at 100
  EXPECT_EQ(k.delay, 20);
  EXPECT_EQ(k.waiting, 20);
  EXPECT_EQ(config_at(c, 120, k).ppo.lr, 3e-4);  // the gated entry is not applied while closed
  EXPECT_EQ(step_schedule_clock(c, k, 160, cols, {std::nan(""), 2.0}), "");  // a NaN column is not met
  EXPECT_EQ(k.delay, 60);
  EXPECT_EQ(config_at(c, 160, k).ppo.entropy_coef, TrainConfig{}.ppo.entropy_coef);  // 150 not reached on the clock
  EXPECT_EQ(step_schedule_clock(c, k, 200, cols, {0.5, 1.0}),
            "schedule entry 1 (at 100 env steps): gate opened after waiting 100 env steps (a 0.5 >= 0.5, b 1 >= 1); later "
            "marks move by 100");
  EXPECT_EQ(k.delay, 100);
  EXPECT_EQ(k.gates_passed, 1);
  EXPECT_EQ(k.waiting, 0);
  EXPECT_EQ(config_at(c, 200, k).ppo.lr, 1e-4);
  EXPECT_EQ(config_at(c, 249, k).ppo.entropy_coef, TrainConfig{}.ppo.entropy_coef);  // 150 + 100 = 250
  EXPECT_EQ(config_at(c, 250, k).ppo.entropy_coef, 0.02);
  EXPECT_EQ(step_schedule_clock(c, k, 240, cols, {0.0, 0.0}), "");  // no gate left: the clock runs
  EXPECT_EQ(k.delay, 100);
  // The same gate never met: it times out once it has waited 150 env steps.
  ScheduleClock t;
  EXPECT_EQ(step_schedule_clock(c, t, 140, cols, {0.0, 0.0}), "");
  EXPECT_EQ(step_schedule_clock(c, t, 240, cols, {0.0, 0.0}), "");  // waited 140
  EXPECT_EQ(step_schedule_clock(c, t, 280, cols, {0.1, 3.0}),
            "schedule entry 1 (at 100 env steps): gate timed out after waiting 180 env steps (a 0.1 < 0.5, b 3 >= 1); "
            "later marks move by 180");
  EXPECT_EQ(config_at(c, 280, t).ppo.lr, 1e-4);
  // The plain config_at counts every gate as opened on time.
  EXPECT_EQ(config_at(c, 150).ppo.entropy_coef, 0.02);
  EXPECT_NE(error_of([&] { ScheduleClock z; (void)step_schedule_clock(c, z, 100, {"a"}, {1.0}); }).find("'b' is not a column"),
            std::string::npos);
}

TrainConfig staged_tiny(int iterations) {
  TrainConfig c = tiny_config();
  c.run.iterations = iterations;
  c.run.checkpoint_every = 2;
  c.run.eval_episodes = 0;
  ScheduleEntry e;
  e.at_steps = 64;  // 4 envs x 8 steps: after iteration 2
  e.set = {{"ppo.entropy_coef", "0.02"}, {"amp.disc_lr", "5.0e-05"}};
  c.schedule = {e};
  return c;
}

TEST(Recipe, RunTrainingEntersTheStageLogsItAndAResumeReDerivesIt) {
  const std::string a = fresh_dir("recipe_a"), b = fresh_dir("recipe_b");
  ASSERT_EQ(run_training(staged_tiny(4), a, ""), 0);
  EXPECT_EQ(slurp(a + "/resumes.txt"),
            "iteration 2 | schedule stage at 64 env steps | amp.disc_lr: 0.0001 -> 5e-05 | ppo.entropy_coef: 0.005 -> 0.02\n");
  const TrainConfig saved = checkpoint_config(a + "/checkpoint.bin");
  EXPECT_EQ(saved.ppo.entropy_coef, 0.02);
  ASSERT_EQ(saved.schedule.size(), 1u);  // the recipe travels with the checkpoint
  // The same run in two sittings: stopped at iteration 2 (before the stage), resumed to 4 with the
  // checkpoint's own config and no key changed by hand.
  ASSERT_EQ(run_training(staged_tiny(2), b, ""), 0);
  TrainConfig cont = checkpoint_config(b + "/checkpoint.bin");
  EXPECT_EQ(cont.ppo.entropy_coef, 0.005);
  cont.run.iterations = 4;
  ASSERT_EQ(run_training(cont, b, b + "/checkpoint.bin"), 0);
  EXPECT_EQ(checkpoint_config(b + "/checkpoint.bin").ppo.entropy_coef, 0.02);
  EXPECT_EQ(slurp(a + "/checkpoint.bin"), slurp(b + "/checkpoint.bin")) << "one sitting and two give the same bytes";
  // The feature-separation report is written at every checkpoint (iterations 2 and 4), from the
  // replay and its own generator: the same in one sitting and in two (rows past 2 dropped on resume).
  const std::string sep = slurp(a + "/amp_separation.csv");
  EXPECT_EQ(sep.substr(0, sep.find('\n')),
            "iteration,env_steps,branch,rank,feature,name,auc,separation,ref_mean,ref_std,pol_mean,pol_std");
  for (const char* b_name : {",frame,", ",seq,", ",gait,"}) {
    EXPECT_NE(sep.find(std::string("2,64") + b_name + "1,"), std::string::npos) << b_name;
    EXPECT_NE(sep.find(std::string("4,128") + b_name + "1,"), std::string::npos) << b_name;
  }
  EXPECT_EQ(sep, slurp(b + "/amp_separation.csv"));
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

// A gate on the log's iteration column (4 envs × 8 steps = 32 env steps per iteration): at 64 env
// steps, until iteration ≥ 5; a plain entry 32 steps after it. The gate holds the clock at 64 from
// iteration 2 to 5 (96 env steps), so the plain entry enters at 192 env steps, not 96; the wait is
// checkpointed, so a run stopped while the gate waits resumes to the same bytes.
TrainConfig gated_tiny(int iterations, double until_iteration) {
  TrainConfig c = tiny_config();
  c.run.iterations = iterations;
  c.run.checkpoint_every = 2;
  c.run.eval_episodes = 0;
  ScheduleEntry g;
  g.at_steps = 64;
  g.set = {{"ppo.entropy_coef", "0.02"}};
  g.until = {{"iteration", until_iteration}};
  g.wait_max = 96;
  ScheduleEntry e;
  e.at_steps = 96;
  e.set = {{"amp.disc_lr", "5.0e-05"}};
  c.schedule = {g, e};
  return c;
}

TEST(Recipe, AGateHoldsTheLaterStagesLogsItsWaitAndSurvivesAResume) {
  const std::string a = fresh_dir("recipe_gate_a"), b = fresh_dir("recipe_gate_b"), t = fresh_dir("recipe_gate_t");
  ASSERT_EQ(run_training(gated_tiny(8, 5), a, ""), 0);
  EXPECT_EQ(slurp(a + "/resumes.txt"),
            "iteration 5 | schedule entry 1 (at 64 env steps): gate opened after waiting 96 env steps (iteration 5 >= 5); "
            "later marks move by 96\n"
            "iteration 5 | schedule stage at 160 env steps (schedule clock 64) | ppo.entropy_coef: 0.005 -> 0.02\n"
            "iteration 6 | schedule stage at 192 env steps (schedule clock 96) | amp.disc_lr: 0.0001 -> 5e-05\n");
  // Stopped at iteration 4, while the gate waits, and resumed with the checkpoint's own config.
  ASSERT_EQ(run_training(gated_tiny(4, 5), b, ""), 0);
  TrainConfig cont = checkpoint_config(b + "/checkpoint.bin");
  EXPECT_EQ(cont.ppo.entropy_coef, 0.005);
  cont.run.iterations = 8;
  ASSERT_EQ(run_training(cont, b, b + "/checkpoint.bin"), 0);
  EXPECT_EQ(slurp(a + "/checkpoint.bin"), slurp(b + "/checkpoint.bin")) << "one sitting and two give the same bytes";
  // A gate that is never met times out after wait_max (96) env steps, and the run goes on.
  ASSERT_EQ(run_training(gated_tiny(8, 1000), t, ""), 0);
  EXPECT_EQ(slurp(t + "/resumes.txt"),
            "iteration 5 | schedule entry 1 (at 64 env steps): gate timed out after waiting 96 env steps (iteration 5 < "
            "1000); later marks move by 96\n"
            "iteration 5 | schedule stage at 160 env steps (schedule clock 64) | ppo.entropy_coef: 0.005 -> 0.02\n"
            "iteration 6 | schedule stage at 192 env steps (schedule clock 96) | amp.disc_lr: 0.0001 -> 5e-05\n");
  // A gate on a column the log does not have is refused before any training.
  TrainConfig bad = gated_tiny(8, 5);
  bad.schedule[0].until = {{"success_walking", 0.5}};
  const std::string msg = error_of([&] { (void)run_training(bad, fresh_dir("recipe_gate_bad"), ""); });
  EXPECT_NE(msg.find("schedule entry 1 (at 64 env steps): key 'schedule.until': 'success_walking' is not a column of this "
                     "run's log (value '0.5'; e.g. "),
            std::string::npos) << msg;
  for (const auto& d : {a, b, t}) std::filesystem::remove_all(d);
}

// A resume that changes by hand a key the schedule has already set would see it set back by the
// stage's re-derivation: refused with the key, the entry and the value. Replacing the schedule
// itself (`--set schedule=[]`, an experiment's branch) makes the same change stick.
TEST(Recipe, AResumeOverrideThatTheScheduleWouldUndoIsRefused) {
  const std::string d = fresh_dir("recipe_override");
  ASSERT_EQ(run_training(staged_tiny(3), d, ""), 0);  // past the stage at 64 env steps
  TrainConfig cont = checkpoint_config(d + "/checkpoint.bin");
  cont.run.iterations = 4;
  TrainConfig bad = cont;
  apply_override(bad, "ppo.entropy_coef=0.05");
  EXPECT_EQ(error_of([&] { (void)run_training(bad, d, d + "/checkpoint.bin"); }),
            "resume --set: key 'ppo.entropy_coef': schedule entry 1 (at 64 env steps) sets it to 0.02, and a resume at 96 "
            "env steps re-applies the schedule, so the value '0.05' would be undone (change the schedule instead, e.g. "
            "--set schedule=[...])");
  TrainConfig branch = cont;
  apply_override(branch, "schedule=[]");
  apply_override(branch, "ppo.entropy_coef=0.05");
  EXPECT_TRUE(branch.schedule.empty());
  ASSERT_EQ(run_training(branch, d, d + "/checkpoint.bin"), 0);
  EXPECT_EQ(checkpoint_config(d + "/checkpoint.bin").ppo.entropy_coef, 0.05);
  const std::string log = slurp(d + "/resumes.txt");  // the dropped schedule is on record too
  EXPECT_NE(log.find("iteration 3 | checkpoint " + d + "/checkpoint.bin | ppo.entropy_coef: 0.02 -> 0.05 | run.iterations: 3 -> 4 | schedule: [{at: 64"),
            std::string::npos) << log;
  EXPECT_NE(log.find("}}] -> (absent)\n"), std::string::npos) << log;
  // A key the schedule does not set changes as before; a bad schedule by hand is refused by entry.
  TrainConfig other = checkpoint_config(d + "/checkpoint.bin");
  other.run.iterations = 5;
  apply_override(other, "ppo.lr=1.0e-4");
  ASSERT_EQ(run_training(other, d, d + "/checkpoint.bin"), 0);
  EXPECT_EQ(checkpoint_config(d + "/checkpoint.bin").ppo.lr, 1e-4);
  TrainConfig c;
  EXPECT_EQ(error_of([&] { apply_override(c, "schedule=[{at: 10, set: {ppo.lr: 5}}]"); }),
            "--set: schedule entry 1 (at 10 env steps): key 'ppo.lr': out of range [1e-08, 1] (value '5')");
  std::filesystem::remove_all(d);
}

TEST(Recipe, AStageThatChangesTheLogColumnsIsRefused) {
  const std::string d = fresh_dir("recipe_cols");
  TrainConfig c = staged_tiny(4);
  c.start.clip_fraction = 0.5;
  c.schedule[0].set = {{"start.below_floor", "0.5"}};
  EXPECT_EQ(error_of([&] { (void)run_training(c, d, ""); }),
            "schedule stage at 64 env steps changes the log's columns (start.below_floor: 0 -> 0.5); keep "
            "start.below_floor on the same side of 0 for the whole run");
  std::filesystem::remove_all(d);
}

// The shipped recipe and every recorded run's recipe still load (keys, values, cross-field rules of
// every stage), and each entry of the shipped schedule changes the config at its mark: an entry
// that changes nothing is a stage the lab book would describe and the run would not have.
TEST(Recipe, TheShippedRecipeAndTheRunsRecipesLoadAndEveryStageChangesTheConfig) {
  const std::filesystem::path dir = std::filesystem::path(UNIRELO_SOURCE_DIR) / "examples/policies/g1_unirelo";
  const TrainConfig c = load_config((dir / "config.yaml").string());
  ASSERT_GE(c.schedule.size(), 2u);
  for (std::size_t i = 0; i < c.schedule.size(); ++i) {
    const std::int64_t m = c.schedule[i].at_steps;
    if (i > 0) {
      EXPECT_LT(c.schedule[i - 1].at_steps, m) << "entry " << i;
    }
    EXPECT_NE(to_yaml(config_at(c, m - 1)), to_yaml(config_at(c, m))) << "entry " << i << " at " << m;
  }
  // Run 17, by hand from the file: two schools split by the start from step 0 (the get-up school of
  // runs 13-16 for the fallen and clip starts, run 12's walking school for the standing starts, half
  // the env steps), the rise in its sum form until 12 M, PPO at a fixed rate until 10 M and held to a
  // KL of 0.01 after, falls ending the episode.
  EXPECT_EQ(c.env.walking_starts, "standing");
  EXPECT_EQ(c.env.standing_fraction, 0.5);
  EXPECT_EQ(c.env.standing_share, "samples");
  EXPECT_TRUE(c.env.fall_termination);
  EXPECT_EQ(c.command.zero_fraction, 0.25);
  EXPECT_EQ(c.reward.gait_contact, 1.0);
  EXPECT_EQ(c.reward.gait_joint_ref, 4.0);
  EXPECT_EQ(c.reward.track_sq, 0.5);
  EXPECT_EQ(c.reward.upper_posture, 0.0);  // run 16 at 32 M and run 13c: it broke the get-up
  EXPECT_EQ(c.ppo.gait_bc, 1.0);
  EXPECT_FALSE(c.ppo.gait_bc_alpha);
  // The pull on run 12's marks per walking sample (twice run 12's env steps at half the samples).
  EXPECT_EQ(config_at(c, 9999999).ppo.gait_bc, 1.0);
  EXPECT_EQ(config_at(c, 10000000).ppo.gait_bc, 0.5);
  EXPECT_EQ(config_at(c, 18000000).ppo.gait_bc, 0.2);
  EXPECT_EQ(config_at(c, 26000000).ppo.gait_bc, 0.0);
  EXPECT_EQ(c.reward.rise_form, "sum");
  EXPECT_EQ(config_at(c, 12000000).reward.rise_form, "product");
  EXPECT_EQ(c.ppo.schedule, "fixed");
  EXPECT_EQ(config_at(c, 9999999).ppo.schedule, "fixed");
  EXPECT_EQ(config_at(c, 10000000).ppo.schedule, "adaptive");
  EXPECT_EQ(c.ppo.desired_kl, 0.01);
  EXPECT_EQ(c.tpp.success, "stood");
  // 16 M: the evaluator's DR, once each posture is kept up half the time; 20 M on the schedule's
  // clock: the walking terms for every start, once the rises hold under DR.
  EXPECT_FALSE(config_at(c, 15999999).env.domain_randomization);
  const TrainConfig dr = config_at(c, 16000000);
  EXPECT_TRUE(dr.env.domain_randomization);
  EXPECT_EQ(dr.env.walking_starts, "standing");
  const TrainConfig all = config_at(c, 20000000);
  EXPECT_EQ(all.env.walking_starts, "all");
  EXPECT_EQ(all.tpp.success, "kept_up");
  EXPECT_EQ(all.reward.track_sq, 0.0);  // the fallen starts never get the upright costs
  EXPECT_TRUE(all.ppo.gait_bc_alpha);   // the pull left (0.2) weighs each sample by its α
  for (const std::size_t gated : {std::size_t{2}, std::size_t{4}}) {
    ASSERT_LT(gated, c.schedule.size());
    EXPECT_EQ(c.schedule[gated].until.size(), gated == 2 ? 3u : 4u) << "entry " << gated;
    EXPECT_GT(c.schedule[gated].wait_max, 0) << "entry " << gated;
  }
  EXPECT_EQ(c.schedule[2].at_steps, 16000000);
  EXPECT_EQ(c.schedule[4].at_steps, 20000000);
  int recipes = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::filesystem::path r = e.path() / "recipe.yaml";
    if (!std::filesystem::exists(r)) continue;
    EXPECT_NO_THROW((void)load_config(r.string())) << r;
    ++recipes;
  }
  EXPECT_GE(recipes, 10);
}

}  // namespace
}  // namespace trainer
