// trainer/config.hpp — the trainer's configuration (YAML via yaml-cpp, `--set key=value`
// overrides). Every key is a dotted path ("ppo.lr"); an unknown key or a bad value is an error that
// names the source (file or "--set"), the key and the value. No torch in this header.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace trainer {

/// The ablation variants of Sec. IV-D plus the full method.
enum class Variant { kFull, kNoTcg, kNoTpp, kSingleScale, kHardGated };
[[nodiscard]] const char* variant_name(Variant v) noexcept;

struct PolicyConfig {
  std::vector<int> actor_hidden{512, 256, 128};   ///< ELU MLP (the anchors' size).
  std::vector<int> critic_hidden{512, 256, 128};
  double init_std = 1.0;                          ///< initial action std (state-independent log-std).
  /// Asymmetric actor-critic (a training aid): the critic also reads the env's privileged group
  /// (height, base and CoM velocity, contacts, ... — TrainEnv::critic_obs_dim). false = the critic
  /// sees the actor's observation (the paper does not say otherwise).
  bool privileged_critic = false;
};

struct PpoConfig {
  double lr = 3e-4;            ///< paper.
  double clip = 0.2;           ///< paper.
  double gamma = 0.99;         ///< paper.
  double lam = 0.95;           ///< paper (GAE λ).
  int epochs = 5;
  int minibatches = 4;
  double entropy_coef = 0.005;
  double value_coef = 1.0;
  double max_grad_norm = 1.0;
  std::string schedule = "fixed";  ///< "fixed" or "adaptive" (KL-targeted lr).
  double desired_kl = 0.01;        ///< target of the adaptive schedule.
  /// PPO learns on reward × reward_scale (logged returns stay unscaled). 0.02 = the control period,
  /// legged_gym's convention: per-step rewards of O(1) then give values of O(1) instead of O(100),
  /// which the critic fits (unscaled, the value loss ran at 10²–10³ and dominated the update).
  double reward_scale = 0.02;
  /// Each minibatch's gradient is summed from this many parts in part order; the discriminator
  /// thread, once its update is done, computes parts beside the PPO thread. 1 = the single-thread
  /// update (bit for bit the earlier one); K > 1 gives the same gradient up to float summation
  /// order, whichever thread computes a part (docs/benchmarks.md).
  int minibatch_parts = 2;
  /// Aid (a training-loss term; 0 = off; needs env.gait_clock): each minibatch's loss adds
  /// gait_bc · mean over its samples and the 12 leg joints of (μ_j(s) − r_j(φ))², r the clock's
  /// swing reference of reward.gait_joint_ref (gait_reference.hpp: leg_offsets at amplitude
  /// reward.gait_joint_amp, in action units Δq / env.action_scale) at the phase the sample saw. The
  /// actor itself then steps in place from the first iterations; PPO shapes it, and a schedule can
  /// take the weight to 0. Nothing of it exists outside the update.
  double gait_bc = 0.0;
  /// Aid, with gait_bc: each sample's term is weighted by the α of its state (the α the reward
  /// stage returned for the step into it; for an episode's first state, the previous episode's
  /// last), so a robot on the ground is not pulled toward stepping. false = every sample weighs 1.
  bool gait_bc_alpha = false;
};

struct AmpConfig {
  std::vector<int> disc_hidden{1024, 512};  ///< same architecture for every branch.
  double disc_lr = 1e-4;
  double weight_decay = 0.0;
  int batch = 512;             ///< reference and policy windows per branch per discriminator step.
  int updates = 8;             ///< discriminator steps per iteration.
  int replay_capacity = 16384; ///< policy windows (with their α) kept in the replay buffer.
  double rho = -1;             ///< style weight ρ of Eq. (1); < 0 = the library's default.
  double gp_weight = -1;       ///< gradient-penalty weight; < 0 = the library's default.
  /// Weight decay of each discriminator's output (logit) layer; < 0 = amp.weight_decay for it too.
  /// A large value on the logit layer alone keeps Φ graded instead of a step (docs/parameters.md).
  double output_weight_decay = -1;
  /// The AMP input normalizer: "reference" = fitted once on reference frames (a joint the clips pin
  /// at one value gets σ ≈ 0 and clamps every policy sample); "joint" = a running estimate over the
  /// reference AND policy batches of every discriminator update (AMP_for_hardware's habit).
  std::string norm = "reference";
  /// Joint velocities in the policy's AMP frames: "measured" (the simulator's q̇) or "difference"
  /// ((q_t − q_{t−1}) / Δt at the control rate, the convention of the reference clips, whose q̇ is
  /// a difference of their positions).
  std::string policy_joint_vel = "measured";
  /// Instance noise: N(0, σ²) added to every normalized input of the discriminator *updates* (both
  /// sides; Φ for the style reward sees the clean windows). 0 = off. Distributions that do not
  /// overlap can be separated by a step; with noise they overlap, and Φ stays graded.
  double input_noise = 0.0;
  /// Where the gradient penalty w_gp ‖∇Φ‖² is taken: "reference" (the paper's, on reference
  /// windows) or "both" (also on the replayed policy windows, each side with half the weight), so
  /// Φ is smooth where the policy is and the style reward keeps a slope there.
  std::string gp_samples = "reference";
  /// AMP features both sides see as 0, so no discriminator can read them: each entry is a joint
  /// (its position and velocity: "left_wrist_roll" masks q.left_wrist_roll and qd.left_wrist_roll)
  /// or one feature by its name (TrainEnv::amp_feature_name, e.g. "key.left_hand.z"). Meant for
  /// the joints the reference clips hold at one value: a policy that does not hold them exactly
  /// is told apart by them alone. Empty = every feature (the paper's).
  std::vector<std::string> masked_joints;
};

struct CommandConfig {
  std::array<double, 2> vx{-0.5, 1.0};   ///< [m/s] in the heading frame H.
  std::array<double, 2> vy{-0.3, 0.3};   ///< [m/s]
  std::array<double, 2> wz{-0.5, 0.5};   ///< [rad/s]
  double zero_fraction = 0.2;            ///< episodes with u = 0 (get-up-to-stand).
};

struct EnvConfig {
  /// "bullet" (the G1 on Bullet), "mujoco" (the same G1 task on MuJoCo) — the engine names of
  /// g1sim::physics_from_name and the evaluator's --sim — or "fake" (tests, benchmarks). A config
  /// saying "g1" (the former name of bullet) reads as "bullet".
  std::string backend = "bullet";
  int num_envs = 64;
  double episode_seconds = 10.0;
  std::vector<std::string> terrains{"flat", "gravel", "slope10", "slope15"};
  bool domain_randomization = true;
  /// Random base-velocity kicks as part of the randomization (g1sim DomainRandomization::pushes);
  /// `unirelo eval` runs without them unless --pushes.
  bool pushes = true;
  std::string templates_path;              ///< empty = the sim's default templates file.
  std::string clips_path;                  ///< empty = the motion part's shipped clips.
  int sim_threads = 0;                     ///< 0 = same as run.threads.
  /// Probability that an episode starts from the standing default pose instead of a fallen template
  /// (a curriculum aid; such episodes do not update the TPP sampler). 0 = the paper's setting.
  double standing_fraction = 0.0;
  /// What standing_fraction is a share of: "episodes" (each reset starts standing with that
  /// probability) or "samples" (aid: the share of the env steps that come from standing starts; each
  /// reset starts standing with p = s L_o / (s L_o + (1 − s) L_s), s the fraction and L_s, L_o the
  /// running mean lengths of standing and other episodes). A standing start that falls after 1 s
  /// gives ~50 steps, a get-up start 500: at 0.75 of the episodes standing, ~70 % of the samples came
  /// from get-up starts (g1_unirelo run 11c).
  std::string standing_share = "episodes";
  /// Curriculum aid for standing starts: once such an episode has fallen (the library's
  /// UprightCondition fall rule: terrain-relative height h < 0.40 m or uprightness o < 0.5) it ends
  /// as a truncation (value-bootstrapped like a time-out) and a new start is drawn, so balance data
  /// is not crowded out by lying steps. Fallen-template episodes are never cut. false = the paper's
  /// setting.
  bool standing_fall_reset = false;
  /// A fall (the library's UprightCondition fall rule) of a robot that is upright, or has stood up
  /// in this episode, ends the episode as a termination: no time-out bootstrap, so the value of
  /// everything after the fall is lost. Takes precedence over standing_fall_reset. Off = the robot
  /// lies on until the time-out.
  bool fall_termination = false;
  /// Who the walking terms are for (aid; "all" = the paper's setting): "standing" gives only the
  /// episodes that start standing a command drawn from `command` and the walking terms (the clock's
  /// rewards reward.gait_contact / swing_unload / swing_height / gait_joint_ref / foot_slip, the
  /// upright costs reward.upper_posture / track_sq / upper_velocity, the swing pull ppo.gait_bc);
  /// fallen-template and clip starts get u = 0 and none of those terms. A get-up school and a walking
  /// school can then share the samples from the first step (g1_unirelo run 17: runs 13a and 16 put
  /// walking on every start, and either the school or the walk failed).
  std::string walking_starts = "all";
  /// q* = q_default + action_scale · a (unitree_rl_gym's 0.25). The get-up poses need |a| ≈ 8 at
  /// knees and hip pitch at 0.25 (docs/parameters.md); a larger scale is an action-space aid.
  double action_scale = 0.25;
  /// Aid (unitree_rl_gym's G1 walking clock; off = the paper's observation): the actor and critic
  /// see [sin 2πφ, cos 2πφ], φ = (t / gait_period) mod 1, after the history while the clock runs
  /// (g1sim::GaitClock, gait_min_command). It widens the observation by 2 rows, so it holds for the
  /// whole run (a schedule cannot change it); `unirelo eval` gives an exported policy its clock from
  /// the sidecar. The rewards that read the phase: reward.gait_contact, swing_height, swing_unload.
  bool gait_clock = false;
  double gait_period = 0.8;  ///< [s]
  /// The clock runs while ‖u_xy‖ or |ω_z| of the command exceeds this; negative: always, so the
  /// policy steps in place under a zero command (unitree_rl_gym's G1 clock never stops).
  double gait_min_command = 0.1;
  /// Aid (an action-space change for training only; 0 = off; needs gait_clock): while the clock
  /// runs, the trainer adds the clock's swing reference (examples/trainer/src/gait_reference.hpp,
  /// shaped by reward.gait_stance and gait_offset) at this amplitude [rad] to the legs' PD targets
  /// of every training step, so exploration starts from stepping in place. The policy's own action
  /// is what PPO stores; its evaluation episodes, `unirelo eval` and the export never add it, so a
  /// schedule takes it to 0 before the policy is shipped.
  double gait_feedforward = 0.0;
  /// Aid (a slope curriculum; 1 = the paper's terrains): the slope terrains are built at this share
  /// of their 10° / 15° (g1sim SimConfig::slope_scale). A schedule raises it; `unirelo eval` uses 1.
  double slope_scale = 1.0;
};

/// Start-state curriculum (training aids; never used by `unirelo eval`): reference-state starts from
/// the get-up clips' frames (placed on the terrain at rest), beginning near the clips' end (squat)
/// and moving toward their start (lying) as the policy succeeds from there.
struct StartConfig {
  double clip_fraction = 0.0;    ///< share of episodes that start from a clip frame (0 = paper).
  double phase_min = 0.85;       ///< initial lowest clip phase drawn (phase 1 = the clip's last frame).
  double phase_floor = 0.0;      ///< the curriculum never goes below this phase.
  double phase_step = 0.05;      ///< phase_min moves by this when the window's success passes `promote`.
  double promote = 0.8;          ///< success rate (clip starts, last `window` episodes) to lower phase_min.
  double demote = 0.3;           ///< success rate under which phase_min goes back up one step.
  int window = 64;               ///< clip-start episodes per curriculum decision.
  double phase_band = 1.0;       ///< clip phases are drawn from [phase_min, min(1, phase_min + band)]
                                 ///< (1 = up to the clip's end; smaller keeps draws near the floor).
  double below_floor = 0.0;      ///< share of clip starts drawn uniformly from [0, phase_min) instead
                                 ///< (lying and sitting frames the curriculum has not reached; they
                                 ///< are logged as "clip_low" and do not move the curriculum).
};

/// HoST's assistive upward force on the torso (a training aid; never in evaluation): F_z = scale ·
/// force while the pelvis is below full_height, fading linearly to 0 at off_height, so standing
/// balance is never assisted. The scale starts at 1 and shrinks by `decay` whenever the share of the
/// last `window` fallen-template episodes that stood up and stayed up passes `promote` (clip starts
/// do not count: near standing they succeed without the pull).
struct AssistConfig {
  double force = 0.0;            ///< peak force [N] (0 = off, the paper). HoST: ~60 % of body weight.
  double full_height = 0.45;     ///< h below which the full force acts [m].
  double off_height = 0.65;      ///< h at and above which no force acts [m].
  double decay = 0.8;            ///< scale ← scale · decay on promotion.
  double promote = 0.6;          ///< success rate that triggers a decay.
  int window = 64;               ///< episodes per decision.
  double min_scale = 0.02;       ///< below this the force switches off for good (demote = 0).
  /// Aid: a success rate below this grows the scale back (scale ← min(1, scale / decay)), and the
  /// scale stays at min_scale instead of switching off: a two-way curriculum like the clip phases'.
  /// 0 = one-way (HoST's). g1_unirelo run 14's rises, learnt with the pull, fell from 0.6-0.7 to 0
  /// within 2 M env steps of the scale passing 0.1, and a one-way pull never came back.
  double demote = 0.0;
  double rearm = 0.0;            ///< one-shot, on resume: set the scale to this (0 = keep the
                                 ///< checkpoint's); cleared once applied, so it is not saved.
};

struct TppConfig {
  double lambda_v = -1, lambda_i = -1, lambda_u = -1;  ///< < 0 = the library's defaults (Eq. 13).
  /// What counts as a success p̂ for the sampler: "stood" (reached the stable-upright condition at
  /// some time) or "kept_up" (stood and did not fall again before the episode ended).
  std::string success = "stood";
};

struct RunConfig {
  std::uint64_t seed = 1;
  int iterations = 1000;
  int steps_per_env = 24;       ///< rollout length per iteration.
  int threads = 2;              ///< torch::set_num_threads and sim threads.
  int checkpoint_every = 100;   ///< iterations; the last iteration always writes one.
  int eval_episodes = 0;        ///< per-env deterministic episodes before/after training (summary).
  bool progress = true;         ///< progress bar on stderr.
  /// Store the AMP replay buffer in checkpoints (true: bit-identical resume; false: a lean
  /// checkpoint, the replay is refilled from fresh rollouts after resume).
  bool checkpoint_replay = true;
  int log_every = 1;            ///< write every k-th iteration's row to train_log.csv (long runs: keep it small).
};

struct RewardConfig {
  /// Eq. (11) hand-over: "paper" = (1 − α)R_rise + αR_cmd; "retain_rise" = R_rise + αR_cmd
  /// (unirelo::TaskBlend; docs/parameters.md gives the measured reason).
  std::string task_blend = "paper";
  /// "sum" (Eq. 11 as written) or "product": R_rise = (w_h + w_o) r_h r_o, a get-up aid (the sum
  /// pays most of the height reward to a pelvis lifted upside down; docs/parameters.md).
  std::string rise_form = "sum";
  /// The collision term counts non-foot/hand terrain contacts only once the robot is upright (the
  /// UprightCondition fall rule passes), as StepSignals::num_undesired_contacts documents; false =
  /// count them at every step (lying robots pay for the contacts a get-up needs).
  bool collision_after_upright = false;
  /// σ_v and σ_ω of R_cmd's kernels exp(−e²/σ) [(m/s)², (rad/s)²]; the paper leaves them open.
  double sigma_lin = 0.25;
  double sigma_yaw = 0.25;
  /// Multiplies Table I's tracking weights (0.65, 1.0): a training aid for the retain_rise blend, under
  /// which R_rise (5.5 standing) would otherwise dwarf the gain of walking (docs/parameters.md). 1 = paper.
  double cmd_scale = 1.0;
  /// Multiplies the linear-velocity tracking weight once more (on top of cmd_scale), a training aid:
  /// under retain_rise the yaw term (zero yaw command: a constant while standing) and the rise
  /// reward both pay a robot that stands still, so only the linear term measures walking.
  double lin_scale = 1.0;
  /// Multiplies the yaw-rate tracking weight once more (on top of cmd_scale), a training aid: with
  /// lin_scale alone the yaw term is 1/8 of the linear one, and a walk that twists the pelvis by
  /// ±1 rad/s at the step frequency loses almost nothing (docs/recipe.md, run 7c). 1 = paper.
  double yaw_scale = 1.0;
  /// Aid: the α that gates the task hand-over, the tracking and clock terms and the style gates is
  /// the largest α of the last `alpha_hold` seconds (per env), not the instantaneous one. α is
  /// recovery progress; with the instantaneous support polygon it drops to ~0.3 whenever a foot is
  /// in the air (the CoM is not over one sole), so every step cost most of the tracking reward
  /// (docs/recipe.md, run 6). 0 = off (the paper).
  double alpha_hold = 0.0;
  /// Aid: −w Σ_j q_j² over the joints the reference clips hold at 0 (and whose default is 0): waist
  /// yaw/roll, hip yaw, shoulder yaw and the six wrist joints. 0 = off (the paper).
  double free_joint_weight = 0.0;
  /// Aid: −upper_posture · α · Σ_j (q_j − q̄_j)² over the waist and both arms (motor indices 12–28),
  /// q̄ the default pose (examples/trainer/src/posture_cost.hpp). Gated by α, so a get-up keeps its
  /// arms free. 0 = off (the paper).
  double upper_posture = 0.0;
  /// The target q̄ of upper_posture for the waist and both arms (17 values, motor indices 12–28)
  /// [rad]; empty = the default pose (all 0). E.g. the authored walks' mean arm pose.
  std::vector<double> upper_pose;
  /// Aid: −upper_velocity · α · min(Σ_j q̇_j², 400) over the waist and both arms (motor indices
  /// 12–28) [rad²/s²]: the upper body's chatter, which the paper's joint-velocity weight (2.5e-7)
  /// does not see. Gated by α like upper_posture. 0 = off (the paper).
  double upper_velocity = 0.0;
  /// Aid: −track_sq · α · min(‖e‖², 16), e Eq. (15)'s normalized tracking error [(v_x − u_x)/0.25,
  /// (v_y − u_y)/0.25, (ω_z − u_ω)/1] in the heading frame (examples/trainer/src/tracking_cost.hpp):
  /// a quadratic tracking cost with a slope where the Gaussian kernels are flat. 0 = off (the paper).
  double track_sq = 0.0;
  /// Gait aid (legged_gym's feet-air-time term; 0 = off, the paper): each touchdown pays
  /// feet_air_time · α · (min(t_air, 2τ) − τ) while |u_xy| > 0.1 m/s; τ = air_time_target [s].
  double feet_air_time = 0.0;
  double air_time_target = 0.4;
  /// Gait aid (legged_gym's `no_fly`; 0 = off): single_stance · α per control step with exactly one
  /// foot in contact, the other up ≤ 2 air_time_target, while |u_xy| > 0.1 m/s.
  double single_stance = 0.0;
  /// Slip aid (unitree_rl_gym's contact_no_vel; 0 = off): −foot_slip · α Σ ‖v_F,xy‖² per control
  /// step over the feet in contact [m²/s²], so moving by sliding the feet costs.
  double foot_slip = 0.0;
  /// Gait aid (unitree_rl_gym's `contact`; 0 = off; needs env.gait_clock): per control step
  /// gait_contact · α · Σ_feet [contact == stance], foot f in stance while its phase
  /// (φ + f · gait_offset) mod 1 < gait_stance, paid while the clock runs (env.gait_min_command).
  double gait_contact = 0.0;
  double gait_stance = 0.55;  ///< stance share of the cycle (unitree_rl_gym: 0.55).
  double gait_offset = 0.5;   ///< right foot's phase lag [cycles] (0.5: alternating).
  /// Gait aid (unitree_rl_gym's `feet_swing_height`; 0 = off; needs env.gait_clock): per control
  /// step −swing_height · α · Σ_feet off the ground (Δh_f − swing_target)², Δh_f the foot's height
  /// above the lower foot along n_W [m], while the clock runs.
  double swing_height = 0.0;
  double swing_target = 0.08;  ///< [m] (unitree_rl_gym: 0.08).
  /// Gait aid (0 = off; needs env.gait_clock): per control step −swing_unload · α · Σ over the feet
  /// in their swing phase of the foot's share of the two feet's normal load, n_Wᵀf_f / Σ_g n_Wᵀf_g
  /// ∈ [0, 1], while the clock runs: a continuous cost that shifting the weight onto the stance foot
  /// lowers before the swing foot can lift (the contact term pays only once it is off the ground).
  double swing_unload = 0.0;
  /// Gait aid (humanoid-gym's `joint_pos`; 0 = off; needs env.gait_clock): per control step
  /// gait_joint_ref · α · (exp(−2d) − 0.2 min(d, 0.5)), d [rad] the distance of the 12 leg joints
  /// to a reference that is the default pose in stance and bends hip pitch, knee and ankle pitch by
  /// (−A, 2A, −A)·sin(π·swing progress) in swing (examples/trainer/src/gait_reference.hpp).
  double gait_joint_ref = 0.0;
  double gait_joint_amp = 0.35;  ///< A [rad] (humanoid-gym: 2 × 0.17 on its hip pitch).
  /// Aid: the swing reference's stance [hip pitch, knee, ankle pitch] of both legs [rad], for
  /// gait_joint_ref, env.gait_feedforward and ppo.gait_bc alike; empty = the default pose's
  /// (−0.1, 0.3, −0.2). The authored walks stand at (−0.37, 0.87, −0.52).
  std::vector<double> gait_stance_pose;
};

/// The open numbers of the method's own equations (Sec. III-C: R^feas of Eq. 8, the recovery energy
/// and progress of Eqs. 9-10, the potential term of the TCG reward), which the paper leaves to the
/// implementer. The defaults are the library's (unirelo::FeasibilityParams, EnergyParams, TcgParams;
/// docs/parameters.md gives each one's reason, and a test keeps the two equal). They shape the
/// training reward only: `unirelo eval` measures margin, α and viability with the library's defaults,
/// so every run is judged by one yardstick.
struct MethodConfig {
  double w_c = 0.5;       ///< (1 − ζ) w_c log(1 + n^c): the lying robot's redundant-support bonus.
  double w_m = 5.0;       ///< ζ w_m m^sup [1/m].
  double w_k = 1.0;       ///< ζ w_k e^knee [1/rad²].
  double w_s = 1.0;       ///< ζ w_s e_slip [s²/m²].
  double w_d = 1.0;       ///< ζ χ w_d e^down [s/m].
  double f_n_min = 20.0;  ///< a site bears load above this normal force [N].
  double zeta_k_h = 20.0; ///< ζ's slope in height [1/m].
  double zeta_h_s = 0.5;  ///< ζ's height switch point [m].
  double zeta_k_o = 8.0;  ///< ζ's slope in uprightness.
  double zeta_o_s = 0.7;  ///< ζ's uprightness switch point.
  /// β of Eq. (9): margin, knee, slip, height, upright, downhill.
  std::array<double, 6> beta{{10.0, 2.0, 1.0, 5.0, 2.0, 2.0}};
  double m_star = 0.01;   ///< m*: required support margin [m].
  double h_star = 0.70;   ///< h*: required terrain-relative base height [m].
  double o_star = 0.90;   ///< o*: required uprightness.
  double e_tol = 0.10;    ///< E_tol: viable iff E ≤ E_tol.
  double e_norm = 4.0;    ///< E_norm: the energy at and above which α = 0; must exceed e_tol.
  double lambda_pot = 2.0;  ///< λ_pot of Eq. (10).
};

/// One step of a recipe: at `at_steps` env steps, the keys of `set` take their values (YAML flow
/// text, as `--set` takes them). A run's effective configuration at s env steps is its base with
/// every entry of at_steps ≤ s applied in order (examples/trainer/src/recipe.hpp).
///
/// A gated entry (`until`, with `wait_max`) also waits until every named log column is at least its
/// value on one iteration's row, and at most `wait_max` env steps past its mark. While it waits
/// the schedule's clock stands still: every later mark moves by the wait, so a stage that needs
/// the previous one's result (the get-up before the walking) gets it whatever the seed's pace.
struct ScheduleEntry {
  std::int64_t at_steps = 0;
  std::vector<std::pair<std::string, std::string>> set;
  std::vector<std::pair<std::string, double>> until;  ///< log column → least value (empty: no gate).
  std::int64_t wait_max = 0;                          ///< a gate's longest wait [env steps]; > 0 iff `until`.
};

/// Where a run is in its schedule: the env steps its gates have held the clock (the schedule's
/// clock is env_steps − delay), how many gated entries have opened, and how long the pending gate
/// has waited. Saved in the trainer's checkpoint, so a resume re-derives the stage exactly.
struct ScheduleClock {
  std::int64_t delay = 0;
  int gates_passed = 0;
  std::int64_t waiting = 0;
};

struct TrainConfig {
  Variant variant = Variant::kFull;
  RewardConfig reward;
  PolicyConfig policy;
  PpoConfig ppo;
  AmpConfig amp;
  CommandConfig command;
  EnvConfig env;
  TppConfig tpp;
  StartConfig start;
  AssistConfig assist;
  RunConfig run;
  MethodConfig method;
  /// The recipe's stages (empty = one stage). Part of the config: a resume re-derives the stage
  /// from the env-step count, so no key is changed by hand.
  std::vector<ScheduleEntry> schedule;
};

/// Loads a YAML file over the defaults. Nested maps become dotted keys. The file must be a regular
/// file (not a directory, FIFO or device) of at most 1 MiB holding exactly one document, a
/// non-empty mapping, each key once.
/// @throws std::runtime_error "<file>:<line>: key '<k>': <reason> (value '<v>')" on unknown keys,
///   bad values and duplicate keys; "<file>: empty config ..." for an empty or comment-only file;
///   "<file>:<line>: a second YAML document ..."; "config <file>: not a regular file".
[[nodiscard]] TrainConfig load_config(const std::string& path);
/// Parses a YAML document held in memory (source names it in errors), with load_config's rules.
[[nodiscard]] TrainConfig parse_config(const std::string& yaml_text, const std::string& source,
                                       TrainConfig base = TrainConfig{});
/// Applies one "key=value" override (value in YAML flow syntax, e.g. `[256, 128]`).
void apply_override(TrainConfig& cfg, const std::string& assignment);
/// The effective configuration as YAML (every key, round-trips through parse_config).
[[nodiscard]] std::string to_yaml(const TrainConfig& cfg);
/// Cross-field checks (positive sizes, ranges ordered, ...). @throws std::runtime_error.
void validate(const TrainConfig& cfg, const std::string& source);
/// `cfg` with every schedule entry of at_steps ≤ env_steps applied in order (idempotent: applying it
/// to its own result changes nothing). @throws std::runtime_error naming the entry on a bad value.
/// Gates count as opened on time (no delay): the config a run whose gates never waited has.
[[nodiscard]] TrainConfig config_at(const TrainConfig& cfg, std::int64_t env_steps);
/// `cfg` with the entries the schedule's clock has reached applied in order: every entry of
/// at_steps ≤ env_steps − clock.delay, up to (not including) the first gated entry not yet opened
/// (the first clock.gates_passed gated entries have opened).
[[nodiscard]] TrainConfig config_at(const TrainConfig& cfg, std::int64_t env_steps, const ScheduleClock& clock);
/// One iteration of the schedule's clock. Once the pending gate's mark is reached the clock is held
/// there (delay and waiting grow by the steps past it, also in the iteration that opens the gate);
/// the gate opens when every `until` column of `row` (named by `columns`) is finite and at least
/// its value, or times out once it has waited wait_max env steps. Returns "" or one line saying
/// which gate opened or timed out, on which values and after how long.
/// @throws std::runtime_error if a gate names a column `columns` lacks.
std::string step_schedule_clock(const TrainConfig& cfg, ScheduleClock& clock, std::int64_t env_steps,
                                const std::vector<std::string>& columns, const std::vector<double>& row);
/// Checks every gate's columns against a log's `columns`; the error names the entry and the column.
void check_schedule_columns(const TrainConfig& cfg, const std::vector<std::string>& columns);
/// All known keys (for `unirelo train --help-keys` and tests).
[[nodiscard]] std::vector<std::string> config_keys();

}  // namespace trainer
