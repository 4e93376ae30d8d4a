// gait_reference_test.cpp — the clock's joint-space swing reference (reward.gait_joint_ref) against
// hand computations and a planar leg's kinematics, then through the trainer's reward stage.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gait_reference.hpp"
#include "trainer/library_reward.hpp"

namespace {

using namespace trainer;

std::array<double, 29> default_q() {
  std::array<double, 29> q{};
  for (std::size_t j = 0; j < q.size(); ++j) q[j] = g1_common::kDefaultAngles[j];
  return q;
}

TEST(GaitReference, TheBumpIsAHalfSineOverEachLegsSwing) {
  const SwingReference r;  // stance 0.55, right leg half a cycle behind
  // Left leg: stance for φ < 0.55, swing peak at φ = 0.55 + 0.45 / 2 = 0.775.
  EXPECT_EQ(swing_bump(0.0, 0, r), 0.0);
  EXPECT_EQ(swing_bump(0.54, 0, r), 0.0);
  EXPECT_NEAR(swing_bump(0.775, 0, r), 1.0, 1e-12);
  EXPECT_NEAR(swing_bump(0.55 + 0.45 / 6, 0, r), 0.5, 1e-12);  // sin(π/6)
  // Right leg: its phase is φ + 0.5, so its swing peak is at φ = 0.275 and φ = 0.775 is its stance.
  EXPECT_NEAR(swing_bump(0.275, 1, r), 1.0, 1e-12);
  EXPECT_EQ(swing_bump(0.775, 1, r), 0.0);
  // Never both legs in swing with a stance share above one half.
  for (int i = 0; i < 1000; ++i) {
    const double phi = i / 1000.0;
    EXPECT_FALSE(swing_bump(phi, 0, r) > 0 && swing_bump(phi, 1, r) > 0) << phi;
    EXPECT_GE(swing_bump(phi, 0, r), 0.0);
    EXPECT_LE(swing_bump(phi, 0, r), 1.0);
  }
}

TEST(GaitReference, TheConfigsShapeIsTheClockTermsStanceAndLag) {
  RewardConfig reward;
  reward.gait_stance = 0.6;
  reward.gait_offset = 0.25;
  const SwingReference r = swing_reference(reward, 0.2);
  EXPECT_EQ(r.amplitude, 0.2);
  EXPECT_EQ(r.stance, 0.6);
  EXPECT_EQ(r.offset, 0.25);
  // The right leg lags by 0.25 cycles: its swing peak, at leg phase 0.8, is at φ = 0.55.
  EXPECT_NEAR(swing_bump(0.55, 1, r), 1.0, 1e-12);
  EXPECT_EQ(swing_bump(0.55, 0, r), 0.0);  // the left leg is in stance there (0.55 < 0.6)
}

TEST(GaitReference, AStancePoseReplacesTheDefaultOfBothLegsPitchJointsAndTheSwingBendsFromIt) {
  RewardConfig reward;
  const SwingReference def = swing_reference(reward, 0.35);  // empty key: the default pose's stance
  EXPECT_EQ(def.stance_pose, (std::array<double, 3>{-0.1, 0.3, -0.2}));
  reward.gait_stance_pose = {-0.37, 0.87, -0.52};  // the authored walks' stance
  const SwingReference r = swing_reference(reward, 0.35);
  // φ = 0.775: the left leg at its swing peak (bump 1), the right leg in stance.
  const auto q = leg_reference(0.775, r);
  EXPECT_NEAR(q[0], -0.37 - 0.35, 1e-12);  // by hand: stance − A, + 2A, − A
  EXPECT_NEAR(q[3], 0.87 + 0.70, 1e-12);
  EXPECT_NEAR(q[4], -0.52 - 0.35, 1e-12);
  EXPECT_EQ(q[6], -0.37);  // the right leg stands at the stance pose exactly
  EXPECT_EQ(q[9], 0.87);
  EXPECT_EQ(q[10], -0.52);
  for (int j : {1, 2, 5, 7, 8, 11}) EXPECT_EQ(q[static_cast<std::size_t>(j)], 0.0) << j;  // roll and yaw: default
  // The offsets (feed-forward, ppo.gait_bc) are the reference minus the default pose: in stance,
  // the stance pose's own offset; every leg phase differs from the default-stance reference by it.
  for (int i = 0; i < 100; ++i) {
    const double phi = i / 100.0;
    const auto a = leg_offsets(phi, r), b = leg_offsets(phi, def);
    EXPECT_NEAR(a[3] - b[3], 0.87 - 0.3, 1e-12) << phi;
    EXPECT_NEAR(a[9] - b[9], 0.87 - 0.3, 1e-12) << phi;
    EXPECT_NEAR(a[0] - b[0], -0.37 + 0.1, 1e-12) << phi;
  }
  EXPECT_EQ(leg_offsets(-1.0, r)[3], 0.0);  // an idle clock: no offset at all
  // The pay is 1 on this reference, and standing in the default pose is now 0.87 m of knee away.
  auto at = default_q();
  for (int j = 0; j < 12; ++j) at[static_cast<std::size_t>(j)] = q[static_cast<std::size_t>(j)];
  EXPECT_NEAR(joint_reference_pay(at.data(), 29, 0.775, r), 1.0, 1e-12);
  EXPECT_LT(joint_reference_pay(default_q().data(), 29, 0.775, r), joint_reference_pay(default_q().data(), 29, 0.775, def));
}

TEST(GaitReference, TheSwingLegBendsWithItsSoleLevelAndItsFootRises) {
  const SwingReference r;
  const auto q = leg_reference(0.775, r);  // left swing peak, right stance
  // By hand: hip pitch −0.1 − 0.35, knee 0.3 + 0.7, ankle pitch −0.2 − 0.35; the other joints default.
  EXPECT_NEAR(q[0], -0.45, 1e-12);
  EXPECT_NEAR(q[3], 1.0, 1e-12);
  EXPECT_NEAR(q[4], -0.55, 1e-12);
  for (int j : {1, 2, 5}) EXPECT_EQ(q[static_cast<std::size_t>(j)], 0.0);
  for (int j = 6; j < 12; ++j) EXPECT_EQ(q[static_cast<std::size_t>(j)], g1_common::kDefaultAngles[static_cast<std::size_t>(j)]);
  // A planar leg (thigh and shank 0.3 m, pitch angles summed down the chain): the sole's pitch is
  // hip + knee + ankle, the same as the default's at every phase, and the ankle rises
  // monotonically with the bump (lift = hip-to-ankle height lost).
  auto ankle_depth = [](double hip, double knee) { return 0.3 * std::cos(hip) + 0.3 * std::cos(hip + knee); };
  const double d0 = ankle_depth(-0.1, 0.3);
  double last_lift = -1;
  for (int i = 0; i <= 20; ++i) {
    const double phi = 0.55 + 0.45 * 0.5 * i / 20.0;  // from touch-off to the swing peak
    const auto qi = leg_reference(phi, r);
    EXPECT_NEAR(qi[0] + qi[3] + qi[4], -0.1 + 0.3 - 0.2, 1e-12);
    const double lift = d0 - ankle_depth(qi[0], qi[3]);
    EXPECT_GT(lift, last_lift);
    last_lift = lift;
  }
  EXPECT_NEAR(last_lift, d0 - (0.3 * std::cos(-0.45) + 0.3 * std::cos(0.55)), 1e-12);
  EXPECT_GT(last_lift, 0.05);  // ~6.6 cm at A = 0.35
}

TEST(GaitReference, ThePayIsOneOnTheReferenceAndFallsWithTheLegDistance) {
  const SwingReference r;
  auto q = default_q();
  // φ = 0.1: the right leg's phase is 0.6, early in its swing; the default pose is d away from
  // its reference, d = b·‖(1, 2, 1)‖ with b the bent amount.
  const double b = 0.35 * std::sin(M_PI * (0.6 - 0.55) / 0.45);
  const double d = b * std::sqrt(1.0 + 4.0 + 1.0);
  EXPECT_NEAR(joint_reference_pay(q.data(), 29, 0.1, r), std::exp(-2 * d) - 0.2 * std::min(d, 0.5), 1e-12);
  // Both legs in stance (φ = 0.5: left 0.5, right 0.0): the default pose pays 1; a 0.3 rad knee
  // error d = 0.3, a 1 rad hip roll error the clamp at 0.5.
  EXPECT_DOUBLE_EQ(joint_reference_pay(q.data(), 29, 0.5, r), 1.0);
  q[9] += 0.3;
  EXPECT_NEAR(joint_reference_pay(q.data(), 29, 0.5, r), std::exp(-0.6) - 0.06, 1e-12);
  q = default_q();
  q[1] = 1.0;
  EXPECT_NEAR(joint_reference_pay(q.data(), 29, 0.5, r), std::exp(-2.0) - 0.1, 1e-12);
  // The upper body is not part of it.
  q = default_q();
  for (int j = 12; j < 29; ++j) q[static_cast<std::size_t>(j)] = 0.7;
  EXPECT_DOUBLE_EQ(joint_reference_pay(q.data(), 29, 0.5, r), 1.0);
  // Idle clock, a model that is not the G1's 29 joints, a NaN angle: nothing.
  EXPECT_EQ(joint_reference_pay(q.data(), 29, -1.0, r), 0.0);
  EXPECT_EQ(joint_reference_pay(q.data(), 12, 0.5, r), 0.0);
  EXPECT_EQ(joint_reference_pay(nullptr, 29, 0.5, r), 0.0);
  q[3] = std::nan("");
  EXPECT_EQ(joint_reference_pay(q.data(), 29, 0.5, r), 0.0);
}

TEST(GaitReference, TheRewardStagePaysTheWeightTimesAlphaTimesThePay) {
  auto q = default_q();
  q[3] += 0.2;  // left knee bent a little
  unirelo::StepSignals<double> s;
  s.h = 0.78;
  s.p_WC = {0.0, 0.0, 0.7};
  s.num_corners = 8;
  for (int c = 0; c < 8; ++c) {
    s.p_WFc[static_cast<std::size_t>(c)] = {(c % 2 ? 0.1 : -0.05), (c < 4 ? 0.1 : -0.1) + (c % 4 < 2 ? 0.03 : -0.03), 0.0};
    s.corner_active[static_cast<std::size_t>(c)] = true;
  }
  s.num_joints = 29;
  s.q = q.data();
  s.command = {0.4, 0.0, 0.0};
  StepResult step;
  step.num_envs = 1;
  step.signals = {&s};
  step.gait_phase = {0.7};
  TrainConfig cfg;
  cfg.env.backend = "fake";
  cfg.env.num_envs = 1;
  cfg.env.gait_clock = true;
  cfg.reward.gait_joint_ref = 3.0;
  cfg.reward.gait_joint_amp = 0.3;
  auto off_cfg = cfg;
  off_cfg.reward.gait_joint_ref = 0.0;
  auto on = make_library_reward(1, cfg, 0.02);
  auto off = make_library_reward(1, off_cfg, 0.02);
  const float phi[3] = {0.f, 0.f, 0.f};
  for (RewardStage* x : {on.get(), off.get()}) {
    x->evaluate(step);
    x->apply_style(phi);
  }
  const auto names = on->term_names();
  ASSERT_EQ(names.back(), "gait_joint_ref");
  const auto off_names = off->term_names();
  EXPECT_EQ(std::find(off_names.begin(), off_names.end(), "gait_joint_ref"), off_names.end());
  const double a = on->alpha(0);
  ASSERT_GT(a, 0.1);
  const SwingReference r{0.3, cfg.reward.gait_stance, cfg.reward.gait_offset};
  const double pay = joint_reference_pay(q.data(), 29, 0.7, r);
  ASSERT_GT(pay, 0.0);
  ASSERT_LT(pay, 1.0);
  const int col = static_cast<int>(names.size()) - 1;
  EXPECT_NEAR(on->term(0, col), 3.0 * a * pay, 1e-12);
  EXPECT_NEAR(on->total(0) - off->total(0), on->term(0, col), 1e-12);  // the column is what the total gains
  // No phases from the env: a clear error, not a silent zero.
  StepResult no_clock = step;
  no_clock.gait_phase.clear();
  EXPECT_THROW(on->evaluate(no_clock), std::logic_error);
}

}  // namespace

namespace trainer {
namespace {

// ppo.gait_bc's sample weight by hand: α clamped under gait_bc_alpha, 1 without, 0 when the episode
// does not walk (env.walking_starts = standing and a fallen start), whatever α is.
TEST(GaitReference, TheSwingPullWeightIsAlphaOrOneAndZeroForAnEpisodeThatDoesNotWalk) {
  EXPECT_EQ(swing_pull_weight(0.3, true, true), 0.3);
  EXPECT_EQ(swing_pull_weight(1.7, true, true), 1.0);
  EXPECT_EQ(swing_pull_weight(-0.2, true, true), 0.0);
  EXPECT_EQ(swing_pull_weight(std::nan(""), true, true), 0.0);
  EXPECT_EQ(swing_pull_weight(0.3, false, true), 1.0);
  EXPECT_EQ(swing_pull_weight(std::nan(""), false, true), 1.0);
  for (const double a : {0.0, 0.3, 1.0, 5.0})
    for (const bool weighted : {false, true}) EXPECT_EQ(swing_pull_weight(a, weighted, false), 0.0);
}

}  // namespace
}  // namespace trainer
