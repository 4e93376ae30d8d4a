// g1_glue_test.cpp — the trainer ↔ library glue on the real backend (the Bullet G1), not the fake
// env: on every control step of a short run, the logged reward terms of every env are recomputed
// from that env's own StepSignals with the library's functions and the config's keys, and the total
// is checked against Eq. (1) over the logged terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gait_reference.hpp"
#include "g1sim/g1sim.hpp"
#include "test_support.hpp"
#include "trainer/app.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/trainer.hpp"
#include "unirelo/task.hpp"
#include "unirelo/terms.hpp"

namespace trainer {
namespace {

/// Four Bullet G1 envs without randomization, 30 steps per iteration, small networks.
TrainConfig small_g1_config() {
  TrainConfig c;
  c.env.backend = "bullet";
  c.env.num_envs = 4;
  c.env.domain_randomization = false;
  c.env.sim_threads = 1;
  c.run.threads = 1;
  c.run.steps_per_env = 30;
  c.run.progress = false;
  c.policy.actor_hidden = {16};
  c.policy.critic_hidden = {16};
  c.amp.disc_hidden = {16};
  c.amp.batch = 16;
  c.amp.updates = 1;
  c.amp.replay_capacity = 256;
  c.ppo.minibatches = 2;
  c.ppo.epochs = 1;
  return c;
}

/// Env e's logged reward term `name` at this step (a failure if the reward stage logs no such term).
double logged_term(const StepView& v, int e, const char* name) {
  const auto names = v.rewards->term_names();
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return it == names.end() ? std::nan("") : v.rewards->term(e, static_cast<int>(it - names.begin()));
}

TEST(TrainerG1Glue, LoggedTermsAreTheLibrarysOnTheEnvsOwnSignals) {
  TrainConfig c = small_g1_config();
  c.env.episode_seconds = 1.0;
  c.env.terrains = {"flat", "slope10"};
  c.env.standing_fraction = 0.5;
  c.amp.rho = 2.0;
  c.reward.task_blend = "retain_rise";
  c.reward.rise_form = "product";
  c.reward.sigma_lin = 0.1;
  c.reward.cmd_scale = 2.0;
  c.reward.free_joint_weight = 0.1;
  auto t = make_trainer(c);
  unirelo::TaskParams<double> tp;
  tp.rise_form = unirelo::RiseForm::kProduct;
  tp.sigma_lin = 0.1;
  tp.w_lin *= 2.0;
  tp.w_yaw *= 2.0;
  int checked = 0, upright = 0;
  t->set_observer([&](const StepView& v) {
    if (!v.training) return;
    auto term = [&](int e, const char* n) { return logged_term(v, e, n); };
    for (int e = 0; e < v.result->num_envs; ++e) {
      if (v.result->blew_up[static_cast<std::size_t>(e)]) continue;
      const auto& s = v.result->sig(e);
      const double rise = unirelo::rise_reward(s.h, s.o, tp);
      const double cmd = unirelo::command_reward(s.v_WR, s.w_WR, s.n_W, s.R_WB, s.command, tp);
      EXPECT_NEAR(term(e, "rise"), rise, 1e-9) << "env " << e << " step " << v.step;
      EXPECT_NEAR(term(e, "cmd"), cmd, 1e-9);
      const double alpha = v.alpha[e];
      EXPECT_NEAR(term(e, "task"), unirelo::task_reward(alpha, rise, cmd, unirelo::TaskBlend::kRetainRise), 1e-9);
      double q2 = 0;
      for (int j : {2, 8, 12, 13, 17, 19, 20, 21, 24, 26, 27, 28}) q2 += s.q[j] * s.q[j];
      EXPECT_NEAR(term(e, "free_joint"), -0.1 * q2, 1e-9);
      // Eq. (1) over the logged terms (reg_total is logged as the subtracted, non-negative sum)
      const double total = unirelo::total_reward(term(e, "task"), term(e, "tcg"), 2.0, term(e, "style"),
                                                 term(e, "reg_total")) +
                           term(e, "free_joint");
      EXPECT_NEAR(term(e, "total"), total, 1e-9);
      EXPECT_NEAR(v.reward[e], total, 1e-9);
      upright += s.h > 0.6 ? 1 : 0;
      ++checked;
    }
  });
  (void)t->run_iteration();
  EXPECT_EQ(checked, 4 * 30);
  EXPECT_GT(upright, 0) << "standing starts exercise the command and α > 0 paths";
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(TrainerG1Glue, AnAidTheScheduleTurnsOnHasItsLogColumnFromTheFirstIteration) {
  // An aid's column exists while its weight is > 0; a stage that turned one on changed the log's
  // columns, and the run stopped at that stage, hours in. Now a key the schedule sets keeps its
  // column for the whole run (0 until the stage).
  const std::string d = test::fresh_dir("glue_aid_cols");
  TrainConfig c = small_g1_config();
  c.run.iterations = 2;
  c.run.checkpoint_every = 1;
  c.run.eval_episodes = 0;
  c.env.standing_fraction = 1.0;  // upright starts: α > 0, so the cost is not gated to 0
  ScheduleEntry e;
  e.at_steps = 120;  // 4 envs × 30 steps: after iteration 1
  e.set = {{"reward.upper_velocity", "0.01"}, {"reward.track_sq", "0.5"}};
  c.schedule = {e};
  ASSERT_EQ(run_training(c, d, ""), 0);
  const std::string log = slurp(d + "/train_log.csv");
  const std::string header = log.substr(0, log.find('\n'));
  EXPECT_NE(header.find(",r_track_sq,r_upper_velocity,"), std::string::npos) << header;
  EXPECT_EQ(header.find("r_upper_posture"), std::string::npos) << "an aid the schedule never names: no column at weight 0";
  EXPECT_NE(slurp(d + "/resumes.txt").find("schedule stage at 120 env steps | reward.track_sq: 0 -> 0.5 | reward.upper_velocity: 0 -> 0.01"),
            std::string::npos)
      << slurp(d + "/resumes.txt");
  EXPECT_EQ(checkpoint_config(d + "/checkpoint.bin").reward.upper_velocity, 0.01);
  // Iteration 1 paid no chatter cost (weight 0), iteration 2 did (weight 0.01, upright starts).
  std::istringstream rows(log);
  std::string line, cell;
  std::getline(rows, line);
  std::size_t col = 0;
  for (std::istringstream h(header); std::getline(h, cell, ',') && cell != "r_upper_velocity";) ++col;
  std::vector<double> cost;
  while (std::getline(rows, line)) {
    std::istringstream r(line);
    for (std::size_t k = 0; k <= col && std::getline(r, cell, ','); ++k) {}
    cost.push_back(std::stod(cell));
  }
  ASSERT_EQ(cost.size(), 2u);
  EXPECT_EQ(cost[0], 0.0);
  EXPECT_LT(cost[1], 0.0);
  std::filesystem::remove_all(d);
}

// The gait clock end to end: the actor and critic get its two rows, the env reports the phase the
// reward reads, and the logged clock terms are recomputed from each env's own signals and phase.
TEST(TrainerG1Glue, GaitClockRowsReachTheNetworksAndItsTermsAreRecomputedFromTheSignals) {
  TrainConfig c = small_g1_config();
  c.env.episode_seconds = 2.0;
  c.env.terrains = {"flat"};
  c.env.standing_fraction = 1.0;
  c.env.gait_clock = true;
  c.env.gait_period = 0.8;
  c.command.vx = {0.3, 0.5};
  c.command.zero_fraction = 0.0;
  c.reward.gait_contact = 0.5;
  c.reward.swing_height = 10.0;
  c.reward.swing_unload = 2.0;
  c.policy.privileged_critic = true;
  auto t = make_trainer(c);
  int checked = 0, running = 0;
  t->set_observer([&](const StepView& v) {
    if (!v.training) return;
    EXPECT_EQ(v.result->actor_dim, 482);
    EXPECT_EQ(v.result->critic_dim, 482 + 43);
    ASSERT_EQ(v.result->gait_phase.size(), 4u);
    auto term = [&](int e, const char* n) { return logged_term(v, e, n); };
    for (int e = 0; e < v.result->num_envs; ++e) {
      if (v.result->blew_up[static_cast<std::size_t>(e)]) continue;
      const auto& s = v.result->sig(e);
      const double phase = v.result->gait_phase[static_cast<std::size_t>(e)];
      const float* obs = v.result->actor(e);
      if (phase < 0) {
        EXPECT_EQ(obs[480], 0.f);
        continue;
      }
      ++running;
      EXPECT_NEAR(obs[480], std::sin(2 * M_PI * phase), 1e-5);
      EXPECT_NEAR(obs[481], std::cos(2 * M_PI * phase), 1e-5);
      const double a = std::clamp(v.alpha[e], 0.0, 1.0);
      double match = 0, swing = 0, unload = 0;
      const double h0 = s.n_W.dot(s.p_WS[0]), h1 = s.n_W.dot(s.p_WS[1]), low = std::min(h0, h1);
      const double l0 = std::max(0.0, s.n_W.dot(s.f_WS[0])), l1 = std::max(0.0, s.n_W.dot(s.f_WS[1]));
      for (int f = 0; f < 2; ++f) {
        bool down = false;
        for (int k = 4 * f; k < 4 * f + 4; ++k) down = down || s.corner_active[static_cast<std::size_t>(k)];
        const double leg = std::fmod(phase + 0.5 * f, 1.0);
        match += down == (leg < 0.55) ? 1.0 : 0.0;
        const double dh = (f == 0 ? h0 : h1) - low - 0.08;
        if (!down) swing += dh * dh;
        if (leg >= 0.55 && l0 + l1 > 0) unload += (f == 0 ? l0 : l1) / (l0 + l1);
      }
      EXPECT_NEAR(term(e, "gait_contact"), 0.5 * a * match, 1e-9) << "env " << e << " step " << v.step;
      EXPECT_NEAR(term(e, "swing_height"), -10.0 * a * swing, 1e-9);
      EXPECT_NEAR(term(e, "swing_unload"), -2.0 * a * unload, 1e-9);
      ++checked;
    }
  });
  (void)t->run_iteration();
  EXPECT_GT(running, 60) << "standing starts under a command run the clock";
  EXPECT_EQ(checked, running);
}

// env.gait_feedforward end to end: in training steps the env receives the policy's action plus the
// swing reference's leg offsets at the phase the policy saw (the sim echoes what it received in the
// newest frame's previous-action rows), PPO's action stays the policy's own, and the trainer's
// evaluation episodes add nothing.
TEST(TrainerG1Glue, GaitFeedforwardAddsTheSwingReferenceToTrainingStepsOnly) {
  TrainConfig c = small_g1_config();
  c.env.episode_seconds = 4.0;  // no time-out inside the observed steps
  c.env.terrains = {"flat"};
  c.env.standing_fraction = 1.0;
  c.env.gait_clock = true;
  c.env.gait_min_command = -1;
  c.env.action_scale = 0.5;
  c.env.gait_feedforward = 0.3;
  auto t = make_trainer(c);
  const SwingReference shape{0.3, c.reward.gait_stance, c.reward.gait_offset};
  std::vector<double> seen_phase;  // the phase each env showed the policy before this step
  int train_checked = 0, offset_steps = 0, eval_checked = 0;
  t->set_observer([&](const StepView& v) {
    const int n = v.result->num_envs, A = 29;
    if (!seen_phase.empty()) {
      for (int e = 0; e < n; ++e) {
        if (v.result->blew_up[static_cast<std::size_t>(e)]) continue;
        const float* obs = v.result->actor(e);
        const float* act = v.actions + static_cast<std::size_t>(e) * A;
        const auto d = v.training ? leg_offsets(seen_phase[static_cast<std::size_t>(e)], shape) : std::array<double, 12>{};
        bool any = false;
        for (int j = 0; j < A; ++j) {
          const double off = j < 12 ? d[static_cast<std::size_t>(j)] / 0.5 : 0.0;
          any = any || off != 0.0;
          EXPECT_NEAR(obs[g1sim::kObsPrevAction + j], act[j] + off, 1e-5) << "env " << e << " joint " << j << " step " << v.step;
        }
        offset_steps += any ? 1 : 0;
        ++(v.training ? train_checked : eval_checked);
      }
    }
    seen_phase = v.result->gait_phase;
  });
  (void)t->run_iteration();
  EXPECT_EQ(train_checked, 4 * 29);
  EXPECT_GT(offset_steps, 4 * 29 / 2) << "the 0.8 s clock puts one leg in swing 90 % of the time";
  seen_phase.clear();
  (void)t->evaluate(1, 5);
  EXPECT_GT(eval_checked, 0);
}

}  // namespace
}  // namespace trainer
