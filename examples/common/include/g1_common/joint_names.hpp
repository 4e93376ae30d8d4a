// g1_common/joint_names.hpp — the Unitree G1 29-DoF joint names in motor order: the one table the
// motion part (URDF kinematics, motion::kJointNames) and the simulator (model loading,
// g1sim::joint_names()) both read, and the default standing pose. Header-only, no dependencies beyond <array>.
#pragma once

#include <array>

namespace g1_common {

/// Actuated joints of the G1 29-DoF (Unitree motor order 0-28; knees are joints 3 and 9).
inline constexpr int kNumJoints = 29;

/// Joint names in Unitree motor order (index = motor index), as the URDF spells them.
inline constexpr std::array<const char*, kNumJoints> kJointNames{
    "left_hip_pitch_joint",      "left_hip_roll_joint",        "left_hip_yaw_joint",
    "left_knee_joint",           "left_ankle_pitch_joint",     "left_ankle_roll_joint",
    "right_hip_pitch_joint",     "right_hip_roll_joint",       "right_hip_yaw_joint",
    "right_knee_joint",          "right_ankle_pitch_joint",    "right_ankle_roll_joint",
    "waist_yaw_joint",           "waist_roll_joint",           "waist_pitch_joint",
    "left_shoulder_pitch_joint", "left_shoulder_roll_joint",   "left_shoulder_yaw_joint",
    "left_elbow_joint",          "left_wrist_roll_joint",      "left_wrist_pitch_joint",
    "left_wrist_yaw_joint",      "right_shoulder_pitch_joint", "right_shoulder_roll_joint",
    "right_shoulder_yaw_joint",  "right_elbow_joint",          "right_wrist_roll_joint",
    "right_wrist_pitch_joint",   "right_wrist_yaw_joint"};

/// The standing pose every part starts from and the PD targets are offsets to [rad], in motor
/// order: unitree_rl_gym's G1 default (hip pitch −0.1, knee 0.3, ankle pitch −0.2 on both legs),
/// every other joint 0.
inline constexpr std::array<double, kNumJoints> kDefaultAngles{
    -0.1, 0, 0, 0.3, -0.2, 0,  // left leg
    -0.1, 0, 0, 0.3, -0.2, 0,  // right leg
    0,    0, 0,                // waist
    0,    0, 0, 0,   0,    0, 0,   // left arm
    0,    0, 0, 0,   0,    0, 0};  // right arm

}  // namespace g1_common
