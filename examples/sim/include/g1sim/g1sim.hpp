// g1sim/g1sim.hpp — the Unitree G1 29-DoF on Bullet (float64 build): batched, thread-parallel
// environments on the four terrains of Sec. III-A, PD control at 200 Hz under a 50 Hz policy,
// the privileged signals s_t (unirelo::StepSignals) and the 5-frame proprioceptive observation o_t.
//
// Frames and units follow docs/conventions.md: world W is z-up, gravity (0, 0, -9.81), SI units.
// Joint order everywhere is the Unitree motor order 0-28 (knees are joints 3 and 9).
//
// Thread model: every environment owns its own btMultiBodyDynamicsWorld and its own RNG seeded from
// (SimConfig::seed, env index, reset count), or from (SimConfig::seed, ResetSpec::seed) alone after a
// ResetSpec::standalone reset. VecEnv::step runs a tbb::parallel_for over envs, so for a
// given seed, N and call sequence the trajectories are bitwise identical whatever the thread count.
// VecEnv itself is not thread-safe: call its members from one thread at a time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "unirelo/core.hpp"
#include "unirelo/state.hpp"

namespace g1sim {

inline constexpr int kNumJoints = 29;   ///< Unitree motor order 0-28.
inline constexpr int kHistory = 5;      ///< proprioceptive history frames in o_t.
/// One observation frame: [q - q_default (29), q̇ (29), g_b (3), ω_b (3), a_{t-1} (29), u_t (3)].
inline constexpr int kFrameDim = 29 + 29 + 3 + 3 + 29 + 3;  // = 96
inline constexpr int kObsDim = kHistory * kFrameDim;        // = 480
/// Rows of the gait clock appended after the history when SimConfig::gait_clock is on (a training
/// aid, not the paper's observation): [sin 2πφ, cos 2πφ] of the clock phase φ. VecEnv::obs_dim().
inline constexpr int kClockDim = 2;

/// The gait clock (SimConfig::gait_clock): a phase the policy sees, as unitree_rl_gym's G1 walking
/// policy does, so a reward can ask each foot to be down in one part of the cycle and up in the
/// other. It is not delayed or noised (on a robot it is the controller's own clock).
struct GaitClock {
  bool enabled = false;       ///< off: the observation is the paper's kObsDim rows, bit for bit.
  double period = 0.8;        ///< cycle length [s] (unitree_rl_gym G1: 0.8).
  /// The clock runs only under a motion command, ‖(v_x, v_y)‖ > min_command or |ω_z| > min_command;
  /// otherwise its rows are 0 (an idle clock says "stand"). A negative value runs it under every
  /// command, zero included (the policy steps in place when told to stand, as unitree_rl_gym's G1).
  double min_command = 0.1;
};
/// Clock phase φ = (t / period) mod 1 ∈ [0, 1) at episode time t ≥ 0 [s].
[[nodiscard]] double gait_phase(double t, double period) noexcept;
/// Whether the clock runs for command u (see GaitClock::min_command).
[[nodiscard]] bool gait_clock_running(const Eigen::Vector3d& u, double min_command) noexcept;

/// Offsets of the blocks inside one observation frame.
inline constexpr int kObsQ = 0, kObsQd = 29, kObsGb = 58, kObsWb = 61, kObsPrevAction = 64, kObsCommand = 93;

/// Privileged (critic) block appended to the actor observation by VecEnv::critic_observations(),
/// computed from the noise-free signals of the current step (no delay). Offsets are relative to the
/// start of the block (row VecEnv::obs_dim() of a critic column); "base frame" is the pelvis frame B.
inline constexpr int kPrivH = 0;             ///< h, terrain-relative base height [m].
inline constexpr int kPrivO = 1;             ///< o = n_Wᵀ z_B.
inline constexpr int kPrivVb = 2;            ///< R_WBᵀ v_WB, pelvis origin velocity (3) [m/s].
inline constexpr int kPrivWb = 5;            ///< R_WBᵀ w_WB, pelvis angular velocity (3) [rad/s].
inline constexpr int kPrivGb = 8;            ///< R_WBᵀ (0, 0, -1), unit gravity direction (3).
inline constexpr int kPrivCom = 11;          ///< R_WBᵀ (p_WC − p_WB), CoM relative to the pelvis (3) [m].
inline constexpr int kPrivComVel = 14;       ///< R_WBᵀ v_WC (3) [m/s].
inline constexpr int kPrivNormal = 17;       ///< R_WBᵀ n_W (3).
inline constexpr int kPrivContact = 20;      ///< site_contact[k] as 0/1, k in Site order (11).
inline constexpr int kPrivForce = 31;        ///< n_Wᵀ f_WS[k] / (mass · 9.81), Site order (11).
inline constexpr int kPrivFriction = 42;     ///< friction coefficient of this episode.
inline constexpr int kPrivilegedDim = 43;
inline constexpr int kCriticObsDim = kObsDim + kPrivilegedDim;  // = 523 (without the gait clock)

using JointArray = std::array<double, kNumJoints>;

/// Unitree joint names in motor order: the shared table g1_common::kJointNames (examples/common).
[[nodiscard]] const std::array<const char*, kNumJoints>& joint_names();

/// The default (standing) pose from the figures (unitree_rl_gym): hip_pitch -0.1, knee 0.3,
/// ankle_pitch -0.2, everything else 0.
[[nodiscard]] JointArray default_pose();

/// Reflected rotor inertia (armature) per joint [kg m²] by motor type; added to the child link's
/// inertia about the joint axis (Bullet has no armature). Keeps the explicit PD stable at dt = 5 ms.
[[nodiscard]] JointArray default_armature();

/// Per-joint PD gains [N m/rad], [N m s/rad]. Defaults from the figures: legs from unitree_rl_gym
/// (hip 100/2, knee 150/4, ankle 40/2), waist and arms from deploy_real/configs/g1.yaml
/// (waist 300/3; shoulder pitch/roll 100/2, shoulder yaw and elbow 50/2, wrists 20/1).
struct Gains {
  JointArray kp;
  JointArray kd;
  Gains();  ///< fills the defaults above.
};

/// Support sites (the set of load-bearing candidates 𝒮 of the library). Sites 0/1 are the feet as
/// StepSignals requires. The contact force of a site is the total contact force on the bodies of its
/// group (see docs/simulation.md), its position is a fixed point on the body (the `site_*` frames of
/// the URDF).
enum class Site : int {
  kLeftFoot = 0, kRightFoot, kLeftKnee, kRightKnee, kLeftHand, kRightHand,
  kLeftElbow, kRightElbow, kPelvis, kTorso, kHead, kCount
};
inline constexpr int kNumSites = static_cast<int>(Site::kCount);  // = 11
[[nodiscard]] const char* site_name(Site s) noexcept;

/// Key bodies whose world positions are reported (reference frame origins of the Bullet links, with
/// the head point = the head_link centre of mass, fixed in the torso frame).
enum class KeyBody : int {
  kLeftFoot = 0, kRightFoot, kLeftHand, kRightHand, kLeftKnee, kRightKnee,
  kLeftElbow, kRightElbow, kPelvis, kTorso, kHead, kCount
};
inline constexpr int kNumKeyBodies = static_cast<int>(KeyBody::kCount);

/// Fallen posture classes, from the pelvis x axis (chest direction) against the terrain normal:
/// x_B·n < -0.5 prone, > 0.5 supine, otherwise side.
enum class Posture : std::uint8_t { kProne = 0, kSupine = 1, kSide = 2 };
[[nodiscard]] const char* posture_name(Posture p) noexcept;

/// Domain randomization (Sec. IV). Every item has an on/off switch; ranges are uniform unless stated.
/// Sampled once per reset (per env) except noise (per control step) and pushes (per event).
struct DomainRandomization {
  bool enabled = true;                ///< master switch; false = nominal model everywhere.

  bool randomize_mass = true;         ///< each link mass (and inertia) scaled by U(mass_scale).
  std::array<double, 2> mass_scale{0.9, 1.1};
  bool randomize_base_mass = true;    ///< extra payload on the pelvis [kg] (unitree_rl_gym: -1..3).
  std::array<double, 2> added_base_mass{-1.0, 3.0};

  bool randomize_damping = true;      ///< viscous joint damping [N m s/rad] applied as torque -d q̇.
  std::array<double, 2> joint_damping{0.0, 0.3};

  bool randomize_friction = true;     ///< terrain/robot friction coefficient on flat and slopes.
  std::array<double, 2> friction{0.5, 1.25};
  /// Paper: U(0.3, 0.6) on gravel, sampled whenever `enabled` (independent of randomize_friction);
  /// with `enabled` false the midpoint 0.45 is used.
  std::array<double, 2> gravel_friction{0.3, 0.6};

  /// New gravel heightfield every reset (heights i.i.d. in ±gravel_amplitude); otherwise the field is
  /// drawn once when the env's terrain becomes gravel.
  bool randomize_gravel = true;
  double gravel_amplitude = 0.02;     ///< paper: ±0.02 m.

  bool observation_noise = true;      ///< additive U(-s, s) noise on the observation blocks.
  double noise_q = 0.01, noise_qd = 1.5, noise_gb = 0.05, noise_wb = 0.2;

  bool delay = true;                  ///< communication delay: the observation is d control steps old,
  int max_delay_steps = 1;            ///< d ~ U{0..max_delay_steps} per reset (1 step = 20 ms).

  bool pushes = true;                 ///< random base velocity kicks.
  double push_interval_s = 5.0;       ///< mean time between pushes (exponential inter-arrival).
  double push_max_vxy = 0.5;          ///< added base velocity, |Δv_x|, |Δv_y| ≤ this [m/s].
};

/// Simulator configuration. Defaults are the unitree_rl_gym G1 settings.
/// The physics engine under the G1 task (g1sim/physics.hpp). MuJoCo is available when the build
/// found it (has_physics()).
enum class Physics { kBullet, kMujoco };

/// "bullet" / "mujoco".
[[nodiscard]] const char* physics_name(Physics p) noexcept;
/// Parses "bullet" / "mujoco". @throws std::invalid_argument naming the value otherwise.
[[nodiscard]] Physics physics_from_name(const std::string& name);
/// Whether this build can make worlds of engine p.
[[nodiscard]] bool has_physics(Physics p) noexcept;

/// Settings of the Bullet backend's constraint solver, which the MuJoCo backend does not read (it
/// has its own solver and native joint limits). SimConfig::bullet.
struct BulletSettings {
  int solver_iterations = 5;    ///< sequential-impulse iterations (see articulated_warmstart).
  /// Warm-start joint-limit rows (SOLVER_USE_ARTICULATED_WARMSTARTING). With it 5 iterations keep
  /// every limit within the tested slack; without it 10 are needed.
  bool articulated_warmstart = true;
  bool split_impulse = false;   ///< split-impulse penetration recovery (off: Baumgarte/ERP).
  /// Build robot–terrain contact rows from one sparse LᵀDL factorization of the joint-space mass
  /// matrix per physics step instead of Bullet's articulated-body pass per row (same rows; ~30 %
  /// fewer instructions per lying control step; docs/simulation.md). false = Bullet's own setup.
  bool factored_contacts = true;
  /// Gravel contacts from our analytic sphere / capsule / box vs heightfield algorithm: per triangle
  /// under a collider the exact closest points or penetration, instead of Bullet's GJK/EPA run per
  /// triangle (same contact definition and manifolds; ~2x the gravel control-step rate,
  /// docs/simulation.md). false = Bullet's own convex-concave path (kept to measure against and for
  /// the golden trajectories recorded with it).
  bool analytic_gravel = true;
  /// Test aid: also compute every factored row's response with Bullet's pass and record the largest
  /// difference (VecEnv::contact_row_stats). Costs what factored_contacts saves.
  bool check_contact_rows = false;
  /// A joint's limit constraint is in the solver only while the joint is within
  /// limit_margin + 2·|q̇|·dt of a limit [rad] (each costs 2 rows); a large value keeps all 29 on.
  double limit_margin = 0.1;
  /// Leave out Bullet's one-step-ahead prediction of the multibody's pose (read only by rigid-body
  /// CCD, which this world has not). Changes no result; false = Bullet's full step (docs/simulation.md,
  /// "Idle work left out").
  bool skip_motion_prediction = true;
  /// Skip the narrow phase of a link–plane pair whose collider's bounding box is farther from the
  /// plane than its manifolds' contact-breaking threshold while those hold no points (flat and
  /// slopes). Changes no result; false = Bullet's narrow phase for every pair.
  bool cull_separated_pairs = true;
};

struct SimConfig {
  Physics physics = Physics::kBullet;  ///< engine; the task, observations and signals are the same.
  int num_envs = 16;
  int num_threads = 0;          ///< 0 = TBB default (all cores); otherwise a tbb::task_arena of this size.
  std::uint64_t seed = 1;
  std::string model_path;       ///< URDF; empty = default_model_path() (repo model, path set by CMake).
  std::string templates_path;   ///< fallen-pose templates; empty = none loaded (reset with index -1 only).
  double dt = 0.005;            ///< physics step [s] (200 Hz PD).
  int decimation = 4;           ///< physics steps per control step (50 Hz policy).
  double action_scale = 0.25;   ///< q* = q_default + action_scale · a.
  Gains gains;
  JointArray armature = default_armature();
  /// The armature actually used is max(armature, armature_floor · kd · dt): with kd·dt/I ≤ 1 the
  /// explicit PD damping step cannot ring at the Nyquist frequency (it did at the wrists).
  double armature_floor = 1.0;
  DomainRandomization dr;
  double episode_seconds = 10;  ///< informational: EnvSignals::timed_out turns true after this.
  BulletSettings bullet;        ///< read by the Bullet backend only (MuJoCo ignores them).
  GaitClock gait_clock;         ///< training aid: clock rows after the history (off by default).
  /// Training aid (a slope curriculum): slopes are built at slope_scale × their class angle (10°, 15°);
  /// their class, and so the signals' terrain label, stays. In (0, 1]; 1 = the paper's terrains,
  /// what `unirelo eval` always uses.
  double slope_scale = 1.0;
  /// Body the assistive wrench of VecEnv::step(actions, assist) acts on (a URDF link name).
  std::string assist_body = "torso_link";
  double blowup_speed = 50.0;   ///< |v_base| [m/s] or |ω_base| > 4× this [rad/s] counts as a blow-up.
  /// A joint further than this beyond its URDF limit [rad], or faster than blowup_joint_speed
  /// [rad/s], also counts as a blow-up: the limit constraint has failed and the state is not the
  /// robot's (the G1's joints reach 20-37 rad/s). Without it such a step's joint-limit penalty
  /// (100 per rad) reached the learner as a reward of hundreds per step.
  double blowup_joint_excess = 0.5;
  double blowup_joint_speed = 100.0;
  bool log_blowups = true;      ///< print one line per blow-up to stderr.
};

/// The armature both engines give motor joint j [kg m²]:
///   I_a,j = max(armature_j, armature_floor · kd_j · dt)
/// (Bullet adds it to the child link's inertia about the joint axis, MuJoCo takes it as the joint's
/// armature). With kd·dt/I ≤ 1 the explicit PD damping step cannot ring at the Nyquist frequency.
[[nodiscard]] double effective_armature(const SimConfig& cfg, int joint);

/// One fallen-pose template ψ_j = [q, g_b, θ_rel, v0, ω0] (Sec. III-D) plus what is needed to place it.
struct FallenTemplate {
  JointArray q{};                                  ///< joint positions [rad].
  Eigen::Vector3d g_b = Eigen::Vector3d(0, 0, -1);  ///< unit gravity direction in the base frame.
  double theta_rel = 0;                            ///< angle between base z axis and terrain normal [rad].
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();    ///< base linear velocity at capture (world) [m/s].
  Eigen::Vector3d w0 = Eigen::Vector3d::Zero();    ///< base angular velocity at capture (world) [rad/s].
  /// World orientation of the pelvis at capture on made_on. Reset re-expresses it relative to the
  /// terrain frame T (flat/gravel: T = W; slopes: W rotated about y so z_T = n_W) of the target terrain:
  /// R_WB' = R_WT' Rz(yaw) R_WTᵀ R_WB.
  Eigen::Quaterniond quat_WB = Eigen::Quaterniond::Identity();
  Posture posture = Posture::kProne;
  unirelo::Terrain made_on = unirelo::Terrain::kFlat;
};

/// A versioned set of templates. File format (text, '#' comments): first non-comment line
/// `g1_fallen_templates v1 <count>`, then one template per line:
/// `posture terrain q0..q28 gbx gby gbz theta_rel v0x v0y v0z w0x w0y w0z qw qx qy qz`
/// with posture ∈ {prone, supine, side} and terrain ∈ {flat, gravel, slope10, slope15}.
/// Ranges TemplateSet::load accepts: every G1 joint range lies inside ±π; a captured fallen pose is
/// nearly at rest, so base speeds beyond these are not a pose but a blow-up (θ_rel ∈ [0, π], g_b and
/// the quaternion unit within 1e-3).
inline constexpr double kTemplateMaxJointAngle = 3.141592653589793;  // [rad]
inline constexpr double kTemplateMaxSpeed = 10.0;                    // [m/s]
inline constexpr double kTemplateMaxAngularSpeed = 50.0;             // [rad/s]

class TemplateSet {
 public:
  TemplateSet() = default;
  /// @throws std::runtime_error "g1sim: templates '<file>' line <n>: ..." naming the field and value
  ///   on any parse error or out-of-range number; also for a missing or non-regular file.
  static TemplateSet load(const std::string& path);
  /// The parser behind load, on a stream (`path` names it in errors).
  static TemplateSet read(std::istream& in, const std::string& path);
  void save(const std::string& path, const std::string& header_comment = "") const;
  [[nodiscard]] int size() const noexcept { return static_cast<int>(items.size()); }
  [[nodiscard]] const FallenTemplate& operator[](int i) const { return items.at(static_cast<std::size_t>(i)); }
  std::vector<FallenTemplate> items;
};

/// How to reset one environment.
struct ResetSpec {
  unirelo::Terrain terrain = unirelo::Terrain::kFlat;
  int template_index = -1;   ///< -1: standing default pose (feet on the surface); else a template.
  Eigen::Vector3d command = Eigen::Vector3d::Zero();  ///< u = [v_x, v_y, ω_z] in the heading frame H.
  std::uint64_t seed = 0;    ///< mixed with (SimConfig::seed, env) for this episode's randomization.
  double yaw = 0;            ///< heading of the base about n_W at reset [rad].
  /// true: the env starts over in a freshly built physics world and terrain, and the episode's
  /// randomization (gravel field, DR, delay, pushes, observation noise) comes from
  /// (SimConfig::seed, seed) alone: not from the env's index or from what ran in it before. The
  /// episode is then the same in any VecEnv, at any batch position (the evaluator's trials).
  bool standalone = false;
};

/// An external wrench in world frame W acting at the centre of mass of one body.
struct Wrench {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();   ///< [N].
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();  ///< about the body's COM [N m].
};

/// The robot's generalised state: what VecEnv::reset_to_state sets and VecEnv::state reads.
struct RobotState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();               ///< pelvis origin.
  Eigen::Quaterniond quat_WB = Eigen::Quaterniond::Identity();  ///< pelvis orientation.
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();               ///< pelvis origin velocity (world).
  Eigen::Vector3d w_WB = Eigen::Vector3d::Zero();               ///< pelvis angular velocity (world).
  JointArray q{}, qd{};                                         ///< joint positions / velocities.
};

/// Simulator-only per-env signals (what the library's StepSignals does not carry), world frame, SI.
struct SimSignals {
  // joint space (motor order)
  JointArray q{}, qd{}, tau{};           ///< positions, velocities, applied torque (PD+damping, last substep).
  JointArray action{}, prev_action{};    ///< a_t and a_{t-1} (raw policy output, unscaled).
  JointArray q_target{};                 ///< PD target q* of the last control step.
  JointArray q_lower{}, q_upper{};       ///< soft limits (0.9 of the URDF range about its centre).

  // base, CoM (the pelvis velocities are StepSignals::v_WR / w_WR: R, the library's "root", is B)
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();   ///< pelvis origin.
  Eigen::Quaterniond quat_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_b = Eigen::Vector3d::Zero();    ///< pelvis angular velocity in the base frame.
  Eigen::Vector3d g_b = Eigen::Vector3d(0, 0, -1);  ///< unit gravity direction in the base frame.
  Eigen::Vector3d v_WC = Eigen::Vector3d::Zero();   ///< whole-body CoM velocity.
  double mass = 0;                                  ///< total (randomized) mass [kg].

  // terrain
  double terrain_height_under_base = 0;             ///< surface height z below the pelvis origin.
  double friction = 1;                              ///< terrain friction of this episode.

  // support
  std::array<bool, kNumSites> site_contact{};       ///< any terrain contact in the site's group.
  std::array<Eigen::Vector3d, kNumKeyBodies> p_WK{};  ///< key-body positions.
  std::uint32_t undesired_contact_mask = 0;         ///< bit b = body b (0 = pelvis, j + 1 = child of joint j).
  std::uint32_t contact_mask = 0;                   ///< every body touching terrain this step (same bits).
  int num_contact_points = 0;                       ///< robot-terrain contact points in the last substep.

  // bookkeeping
  double t = 0;              ///< time since reset [s].
  int step = 0;              ///< control steps since reset.
  /// The library's fall rule, unirelo::UprightCondition defaults: h < h_fall (0.40 m) or o < o_fall
  /// (0.5), non-finite h or o included (as the trainer and the evaluator judge falls).
  bool fallen = false;
  bool timed_out = false;    ///< t ≥ episode_seconds.
  bool blew_up = false;      ///< this env was reset after a blow-up during the last step.
  int template_index = -1;   ///< what it was reset from (-1 standing, -2 reset_from_template, -3 reset_to_state).
  int delay_steps = 0;       ///< sampled communication delay of this episode.
  /// Gait-clock phase φ = gait_phase(t, period) of the current observation while the clock runs
  /// (SimConfig::gait_clock on and a motion command); −1 otherwise.
  double gait_phase = -1;
};

/// Privileged per-env signals, refreshed after every control step (and reset): the library's
/// StepSignals<double> — one copy of every quantity it defines (terrain, n_W, h, o, R_WB, p_WC,
/// v_WR, w_WR, sole corners, sites p_WS / f_WS (the first kNumSites of them), v_WF, knee, command,
/// num_undesired_contacts) — plus the simulator's own SimSignals. The library's joint pointers point
/// at the JointArrays of the same object (re-seated by copy and assignment, so copies are safe);
/// `q`, `qd`, ... name the arrays.
struct EnvSignals : unirelo::StepSignals<double>, SimSignals {
  using SimSignals::q;
  using SimSignals::qd;
  using SimSignals::tau;
  using SimSignals::action;
  using SimSignals::prev_action;
  using SimSignals::q_lower;
  using SimSignals::q_upper;

  /// This object seen as the library's type (kept for call sites written against the former
  /// separate copy; new code can pass an EnvSignals wherever a StepSignals<double> is expected).
  const unirelo::StepSignals<double>& lib;

  EnvSignals() : lib(*this) { point_joints(); }
  EnvSignals(const EnvSignals& o) : unirelo::StepSignals<double>(o), SimSignals(o), lib(*this) { point_joints(); }
  EnvSignals& operator=(const EnvSignals& o) {
    unirelo::StepSignals<double>::operator=(o);
    SimSignals::operator=(o);
    point_joints();
    return *this;
  }
  ~EnvSignals() = default;

 private:
  void point_joints() {
    auto& L = static_cast<unirelo::StepSignals<double>&>(*this);
    L.num_joints = kNumJoints;
    L.q = SimSignals::q.data();
    L.qd = SimSignals::qd.data();
    L.tau = SimSignals::tau.data();
    L.action = SimSignals::action.data();
    L.prev_action = SimSignals::prev_action.data();
    L.q_lower = SimSignals::q_lower.data();
    L.q_upper = SimSignals::q_upper.data();
  }
};

class VecEnv {
 public:
  /// Loads the model and templates, builds num_envs worlds (flat, standing pose) and resets them.
  /// @throws std::runtime_error for a bad model/template file (message names the element and line),
  /// std::invalid_argument for bad config values.
  explicit VecEnv(const SimConfig& config);
  ~VecEnv();
  VecEnv(const VecEnv&) = delete;
  VecEnv& operator=(const VecEnv&) = delete;

  [[nodiscard]] int num_envs() const noexcept;
  [[nodiscard]] const SimConfig& config() const noexcept;

  /// Rebuilds env's terrain if needed, randomizes (DR), poses the robot (standing default pose or the
  /// template, placed so the lowest collision point touches the surface), refreshes signals and fills
  /// the whole observation history with the reset frame.
  /// @throws std::invalid_argument if env or template_index is out of range.
  void reset(int env, const ResetSpec& spec);

  /// Resets every env with the same spec (the per-env RNG differs by env index anyway).
  void reset_all(const ResetSpec& spec);

  /// Like reset() but from an arbitrary template (ignores spec.template_index), raised `lift` metres
  /// above the touching placement (the template generator drops robots this way).
  void reset_from_template(int env, const ResetSpec& spec, const FallenTemplate& psi, double lift = 0);

  /// Changes env's command u mid-episode (it appears in the next observation frame).
  void set_command(int env, const Eigen::Vector3d& command);

  /// One control step for all envs: actions is kNumJoints × num_envs, column-major (one column per
  /// env, contiguous). Runs `decimation` PD+physics substeps per env in parallel (TBB). A non-finite
  /// action or state, or a runaway velocity, resets that env to the standing pose (blow-up).
  void step(const float* actions);
  /// Same with double actions.
  void step(const double* actions);
  /// Same, with an assistive wrench per env on SimConfig::assist_body, applied at every physics
  /// substep: `assist` is nullptr (none) or num_envs wrenches. A zero wrench is the same as none
  /// (bit for bit). @throws std::invalid_argument if a wrench is not finite.
  void step(const float* actions, const Wrench* assist);
  void step(const double* actions, const Wrench* assist);

  /// The robot state of env now (as in signals(env); the terrain contacts are signals().contact_mask).
  [[nodiscard]] RobotState state(int env) const;
  /// Everything reset() does (terrain, domain randomization, command, history fill; spec.template_index
  /// is ignored), then sets the robot state x instead of a pose. With place_on_ground the robot is
  /// shifted vertically as reset() places templates (lowest collision point 0.5 mm above the surface;
  /// x, y, orientation, velocities kept). The PD target becomes x.q.
  /// @throws std::invalid_argument if env is out of range or x is not finite.
  void reset_to_state(int env, const ResetSpec& spec, const RobotState& x, bool place_on_ground);

  /// Scales env's PD gains: kp_j → kp_scale · kp_j, kd_j → kd_scale · kd_j (default 1, 1). Kept across
  /// resets until changed. The armature floor keeps using the unscaled SimConfig gains.
  /// @throws std::invalid_argument if env is out of range or a scale is negative or not finite.
  void set_gain_scale(int env, double kp_scale, double kd_scale);

  /// critic_obs_dim() × num_envs, column-major float, one column per env: rows 0..obs_dim()-1 are
  /// the actor observation (same bytes as observations()), then the privileged block (kPriv*).
  /// Computed on the first call after a step or reset; the pointer stays valid for the VecEnv's lifetime.
  [[nodiscard]] const float* critic_observations() const;

  [[nodiscard]] const EnvSignals& signals(int env) const;
  /// obs_dim() × num_envs, column-major float. Within a column the newest frame comes FIRST
  /// (rows 0..95 = frame t, 96..191 = frame t-1, ...); with the gait clock its kClockDim rows follow
  /// the history (rows kObsDim, kObsDim + 1).
  [[nodiscard]] const float* observations() const noexcept;
  /// Rows of one observation column: kObsDim, plus kClockDim with SimConfig::gait_clock.
  [[nodiscard]] int obs_dim() const noexcept;
  /// Rows of one critic column: obs_dim() + kPrivilegedDim.
  [[nodiscard]] int critic_obs_dim() const noexcept { return obs_dim() + kPrivilegedDim; }

  [[nodiscard]] const TemplateSet& templates() const noexcept;
  /// Total blow-ups since construction, and whether env blew up in the last step.
  [[nodiscard]] int blowups() const noexcept;
  [[nodiscard]] bool blew_up(int env) const;

  /// Surface height z(x, y) of env's terrain (world), e.g. for heat maps / σ_h.
  [[nodiscard]] double terrain_height(int env, double x, double y) const;
  /// Surface normal of env's terrain at (x, y) (gravel: per-cell heightfield normal).
  [[nodiscard]] Eigen::Vector3d terrain_normal(int env, double x, double y) const;

  /// Nominal total mass of the model [kg] (no randomization).
  [[nodiscard]] double model_mass() const noexcept;
  /// URDF link names of the rigid bodies, in the bit order of SimSignals::contact_mask (0 = pelvis,
  /// j + 1 = child link of motor joint j; fixed children are merged into their parent).
  [[nodiscard]] std::vector<std::string> body_names() const;

  /// Cumulative seconds spent in physics (stepSimulation) and in signal extraction over all steps
  /// and envs (summed thread time; for benchmarks).
  [[nodiscard]] double physics_seconds() const noexcept;
  [[nodiscard]] double signals_seconds() const noexcept;
  void set_timing(bool on);  ///< timing is off by default (it costs two clock reads per env step).

  /// Contact-row bookkeeping summed over envs (SimConfig::bullet: factored_contacts / check_contact_rows).
  struct ContactRowStats {
    long long factored_rows = 0;       ///< rows whose response came from the factored mass matrix
    long long bullet_manifolds = 0;    ///< manifolds left to Bullet's setup (unsupported pairs)
    double max_response_error = 0;     ///< check mode: max |Δ_factored − Δ_bullet|∞ / |Δ_bullet|∞
    long long culled_pairs = 0;        ///< collision pairs skipped as out of reach (cull_separated_pairs)
    long long narrow_phase_pairs = 0;  ///< pairs handed to Bullet's narrow phase while culling is on
  };
  [[nodiscard]] ContactRowStats contact_row_stats() const;

  /// Test hook: overwrite env's joint velocity j (e.g. with NaN) to provoke a blow-up.
  void debug_poke_joint_velocity(int env, int joint, double value);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Joint configuration of the standing reset on terrain xi facing `yaw`: the default pose with the
/// ankles pitched/rolled so the soles lie on a slope (flat/gravel: the default pose).
[[nodiscard]] JointArray standing_pose(unirelo::Terrain xi, double yaw = 0);
/// The same for a slope of angle `slope_angle` [rad] rising toward +x (0: the default pose).
[[nodiscard]] JointArray standing_pose(double slope_angle, double yaw);

/// Slope angle of a terrain class [rad] (0 for flat/gravel). Slopes rise toward +x: z = tan(θ) x,
/// so the downhill direction is -x and n_W = (-sin θ, 0, cos θ).
[[nodiscard]] double slope_angle(unirelo::Terrain xi) noexcept;

/// The terrain frame's rotation R_WT: W turned by −θ = −slope_angle(xi) about y, so that
///   R_WT = [[cos θ, 0, −sin θ], [0, 1, 0], [sin θ, 0, cos θ]],  z_T = R_WT e_z = n_W = (−sin θ, 0, cos θ),
/// x_T = (cos θ, 0, sin θ) runs up the slope (identity on flat and gravel). The one definition of the
/// slope rotation: the task, the terrain geometry, both physics engines and the trainer's clip
/// starts take it from here (as a matrix or a quaternion).
/// With slope_scale (SimConfig::slope_scale) the rotation of the slope as built, by θ · slope_scale.
[[nodiscard]] Eigen::AngleAxisd slope_rotation(unirelo::Terrain xi, double slope_scale = 1.0) noexcept;

/// Default model path compiled into the library (the repo's examples/models/g1/g1_29dof.urdf).
[[nodiscard]] std::string default_model_path();
/// Default templates path (examples/data/templates/g1_fallen.txt).
[[nodiscard]] std::string default_templates_path();

}  // namespace g1sim
