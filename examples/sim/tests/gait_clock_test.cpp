// gait_clock_test.cpp — the gait clock (SimConfig::gait_clock, a training aid): its phase by hand,
// the two rows after the history, that it changes nothing else, and the critic layout around it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "g1sim/g1sim.hpp"

namespace {

using namespace g1sim;

SimConfig clock_config(bool clock) {
  SimConfig c;
  c.num_envs = 2;
  c.num_threads = 1;
  c.seed = 5;
  c.log_blowups = false;
  c.gait_clock.enabled = clock;
  return c;
}

TEST(GaitClock, PhaseAndRunningByHand) {
  EXPECT_DOUBLE_EQ(gait_phase(0.0, 0.8), 0.0);
  EXPECT_NEAR(gait_phase(0.2, 0.8), 0.25, 1e-12);
  EXPECT_NEAR(gait_phase(1.0, 0.8), 0.25, 1e-12);   // 1.25 cycles
  EXPECT_NEAR(gait_phase(2.3, 1.0), 0.3, 1e-12);
  for (double t = 0; t < 20; t += 0.37) {            // always in [0, 1)
    const double p = gait_phase(t, 0.8);
    EXPECT_GE(p, 0.0);
    EXPECT_LT(p, 1.0);
  }
  const double one_period = gait_phase(0.8, 0.8);    // a whole cycle: 0 (or 0 after the wrap guard)
  EXPECT_TRUE(one_period < 1e-12 || one_period > 1 - 1e-12) << one_period;
  EXPECT_LT(one_period, 1.0);
  EXPECT_TRUE(gait_clock_running(Eigen::Vector3d(0.2, 0, 0), 0.1));
  EXPECT_TRUE(gait_clock_running(Eigen::Vector3d(0, -0.15, 0), 0.1));
  EXPECT_TRUE(gait_clock_running(Eigen::Vector3d(0, 0, 0.3), 0.1));
  EXPECT_FALSE(gait_clock_running(Eigen::Vector3d(0.05, 0.05, 0), 0.1));  // |u_xy| = 0.0707
  EXPECT_FALSE(gait_clock_running(Eigen::Vector3d::Zero(), 0.1));
  EXPECT_TRUE(gait_clock_running(Eigen::Vector3d::Zero(), -1.0));  // negative: always
  EXPECT_TRUE(gait_clock_running(Eigen::Vector3d(0.05, 0, 0), -0.5));
}

// min_command < 0: the clock runs under a zero command (stepping in place).
TEST(GaitClock, ANegativeThresholdRunsTheClockUnderAZeroCommand) {
  SimConfig c = clock_config(true);
  c.gait_clock.min_command = -1;
  VecEnv on(c);
  on.reset_all(ResetSpec{});
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints), 0.0f);
  for (int k = 0; k < 10; ++k) on.step(a.data());
  const double ang = 2 * M_PI * (0.2 / 0.8);
  EXPECT_NEAR(on.observations()[kObsDim], std::sin(ang), 1e-5);
  EXPECT_NEAR(on.signals(0).gait_phase, 0.25, 1e-9);
}

TEST(GaitClock, ObservationSizes) {
  VecEnv off(clock_config(false)), on(clock_config(true));
  EXPECT_EQ(off.obs_dim(), kObsDim);
  EXPECT_EQ(off.critic_obs_dim(), kCriticObsDim);
  EXPECT_EQ(on.obs_dim(), kObsDim + kClockDim);
  EXPECT_EQ(on.critic_obs_dim(), kObsDim + kClockDim + kPrivilegedDim);
}

// Under a walking command the two rows are sin/cos of 2π (t / 0.8 mod 1) at every step, the phase is
// in the signals, and the history rows are the same bytes as without the clock (same seed, DR on).
TEST(GaitClock, RowsFollowTheEpisodeTimeAndChangeNothingElse) {
  VecEnv off(clock_config(false)), on(clock_config(true));
  ResetSpec spec;
  spec.command = Eigen::Vector3d(0.5, 0, 0);
  spec.seed = 17;
  for (VecEnv* env : {&off, &on}) env->reset_all(spec);
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints), 0.05f);
  const int D = on.obs_dim();
  for (int k = 0; k <= 60; ++k) {
    for (int e = 0; e < 2; ++e) {
      const float* col = on.observations() + static_cast<std::ptrdiff_t>(e) * D;
      const double t = k * 0.02;
      const double phi = std::fmod(t / 0.8, 1.0);
      const double ang = 2 * M_PI * phi;
      ASSERT_NEAR(col[kObsDim], std::sin(ang), 1e-5) << "step " << k;
      ASSERT_NEAR(col[kObsDim + 1], std::cos(ang), 1e-5) << "step " << k;
      const double sig_phi = on.signals(e).gait_phase;
      ASSERT_NEAR(std::min(std::abs(sig_phi - phi), 1 - std::abs(sig_phi - phi)), 0.0, 1e-9) << "step " << k;
      ASSERT_EQ(off.signals(e).gait_phase, -1.0);
      ASSERT_EQ(std::memcmp(col, off.observations() + static_cast<std::ptrdiff_t>(e) * kObsDim, sizeof(float) * kObsDim), 0)
          << "history rows differ at step " << k << " env " << e;
    }
    on.step(a.data());
    off.step(a.data());
  }
}

// No motion command: the rows are 0 and the phase −1; a command set mid-episode starts the clock at
// the episode's time (not at 0).
TEST(GaitClock, IdleWithoutACommandAndStartsWithOne) {
  VecEnv on(clock_config(true));
  on.reset_all(ResetSpec{});
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints), 0.0f);
  for (int k = 0; k < 5; ++k) on.step(a.data());
  const int D = on.obs_dim();
  EXPECT_EQ(on.observations()[kObsDim], 0.f);
  EXPECT_EQ(on.observations()[kObsDim + 1], 0.f);
  EXPECT_EQ(on.signals(0).gait_phase, -1.0);
  on.set_command(0, Eigen::Vector3d(0, 0, 0.4));
  on.step(a.data());  // step 6: t = 0.12 s
  const double ang = 2 * M_PI * (0.12 / 0.8);
  EXPECT_NEAR(on.observations()[kObsDim], std::sin(ang), 1e-5);
  EXPECT_NEAR(on.observations()[kObsDim + 1], std::cos(ang), 1e-5);
  EXPECT_NEAR(on.signals(0).gait_phase, 0.15, 1e-9);
  EXPECT_EQ(on.observations()[D + kObsDim], 0.f);  // env 1 still has no command
  EXPECT_EQ(on.signals(1).gait_phase, -1.0);
}

// Critic columns: the whole actor column (clock included), then the privileged block.
TEST(GaitClock, CriticColumnsCarryTheClockBeforeThePrivilegedBlock) {
  VecEnv on(clock_config(true));
  ResetSpec spec;
  spec.command = Eigen::Vector3d(0.3, 0, 0);
  on.reset_all(spec);
  std::vector<float> a(static_cast<std::size_t>(2 * kNumJoints), 0.0f);
  for (int k = 0; k < 7; ++k) on.step(a.data());
  const int D = on.obs_dim(), C = on.critic_obs_dim();
  for (int e = 0; e < 2; ++e) {
    const float* col = on.critic_observations() + static_cast<std::ptrdiff_t>(e) * C;
    EXPECT_EQ(std::memcmp(col, on.observations() + static_cast<std::ptrdiff_t>(e) * D, sizeof(float) * D), 0);
    EXPECT_FLOAT_EQ(col[D + kPrivH], static_cast<float>(on.signals(e).h));
    EXPECT_FLOAT_EQ(col[D + kPrivO], static_cast<float>(on.signals(e).o));
    EXPECT_FLOAT_EQ(col[D + kPrivFriction], static_cast<float>(on.signals(e).friction));
  }
}

TEST(GaitClock, BadSettingsAreRefusedByName) {
  for (double period : {0.0, -1.0, std::nan("")}) {
    SimConfig c = clock_config(true);
    c.gait_clock.period = period;
    try {
      VecEnv env(c);
      ADD_FAILURE() << "period " << period << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("gait_clock"), std::string::npos) << e.what();
    }
  }
  SimConfig c = clock_config(true);
  c.gait_clock.min_command = -1.5;
  EXPECT_THROW(VecEnv env(c), std::invalid_argument);
  c.gait_clock.min_command = std::nan("");
  EXPECT_THROW(VecEnv env(c), std::invalid_argument);
  c = clock_config(false);  // an off clock's numbers are not read
  c.gait_clock.period = 0;
  EXPECT_NO_THROW(VecEnv env(c));
}

}  // namespace
