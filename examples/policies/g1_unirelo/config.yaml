# g1_unirelo — the recipe of the unified policy (run 17): one G1 policy that gets up from prone,
# supine and side, stays up and walks on command on flat, gravel, 10° and 15° slopes. The whole
# run, from random weights, is this file: `unirelo train --config examples/policies/g1_unirelo/config.yaml`.
# Run 17 against run 16 (run16/recipe.yaml, docs/recipe.md): two schools side by side from the first
# step, split by the start (env.walking_starts: standing). The fallen and clip starts keep run 16's
# get-up school (u = 0, no clock rewards, no swing pull, no upright costs); the standing starts, half
# the env steps, get run 12's walking school (the commands, the clock's rewards, the swing pull
# 1.0 -> 0 on run 12's marks per walking sample, the slope of the tracking cost until 20 M).
# - Run 16's school rose from all three postures by 14.8 M and kept its rises through DR, the
#   commands, the clock's rewards and the swing pull brought one per stage from 16 M, but no stage
#   made it step: a mature stand-still policy shuffled at most (experiment x7: the pull at 1.0 for
#   5.3 M env steps). Run 12, whose standing starts had the walking school from step 0 (0.95 of the
#   episodes), walked at CTE 0.6 by 12 M and never rose; run 13a put the walking terms on every
#   start and its school never rose.
# - Stage 1, 0-16 M: both schools. The school's rise reward in its sum form until 12 M, the product
#   form after; PPO at a fixed 3e-4 until 10 M, held to a KL of 0.01 after (run 16); the two-way
#   300 N pull on fallen starts; DR off; the sampler counts a rise (tpp.success stood).
# - Stage 2, from 16 M once each posture's starts are kept up half the time (at most 10 M later):
#   the evaluator's DR.
# - Stage 3, 20 M on the schedule's clock, once the rises hold under DR and the standing starts (the
#   walkers) are kept up 0.6 of the time (at most 12 M later): the
#   walking terms for every start (env.walking_starts: all; the command active through the
#   recovery, tracking gated by α as in Eq. (11)), a success is a rise kept up.
# - Stage 4, 24 M: more fallen templates (the evaluator's starts); 28 M on: the terrains.
# From run 12: the own rises and the own walks as the references, yaw_scale 2.5, retain_rise, the
# linear tracking term x8, α held over 0.5 s, the clock's terms. Not in run 17: the upper-posture
# cost (run 16 at 32 M and run 13c: the α-gated upright costs broke the get-up).
# The stages are the `schedule:` at the end; a resume (for time) re-derives its stage from the
# checkpoint's env steps and the schedule's clock, so no key is changed by hand. Every training aid
# is a named key below, off in `unirelo eval`, and listed in docs/recipe.md with its reason.
variant: full
env:
  backend: bullet
  num_envs: 128
  episode_seconds: 10          # Protocol A/B horizon
  terrains: [flat]             # slope 10° from 28 M (3° -> 10° by 34 M), gravel 37 M, slope 15° 40 M
  domain_randomization: false  # the evaluator's default DR from 16 M, once the rises come (the flat get-up run: off until it rose)
  pushes: false                # the evaluator applies none
  sim_threads: 2
  clips_path: examples/data/motions_own/manifest_walks.txt   # own rises, own walks (docs/motions.md); the run's
                                                       #   commands are run from the repository root
  standing_fraction: 0.5       # aid: the env steps from standing starts (the walking school's share); 0.4 from 24 M
  standing_share: samples      # aid: standing_fraction is a share of the samples, not of the episodes (a
                               #   standing start that falls at 1 s gives 50 steps, a get-up start 500)
  walking_starts: standing     # aid: the walking terms and the commands for standing starts only; all from 20 M
  fall_termination: true       # a fall after being upright ends the episode, unbootstrapped (run 13b: without
                               #   it the school's standing starts sat down, 0.88 s up at 6.6 M)
  action_scale: 0.5            # aid: the get-up poses need |a| ~ 8 at 0.25 (docs/parameters.md)
  gait_clock: true             # aid (unitree_rl_gym G1): [sin, cos] of a 0.8 s phase after the history
  gait_period: 0.8             #   widens the observation to 482
  gait_min_command: -1         # the clock always runs (unitree_rl_gym's G1; runs 5a, 5b, 5)
start:
  clip_fraction: 0.82          # aid: 0.82 of the non-standing starts on get-up clip frames, from step 0; 0.5 from 24 M
  phase_min: 0.85
  phase_floor: 0.0
  phase_step: 0.05
  promote: 0.65
  demote: 0.3
  window: 64
  below_floor: 0.5             # aid: half the clip starts on lying/sitting frames below the curriculum floor
assist:
  force: 300                   # aid (HoST): upward pull on the torso, decays with success to 0 (docs/getup.md: 300 N)
  full_height: 0.45
  off_height: 0.65
  decay: 0.8
  promote: 0.5
  window: 64
  min_scale: 0.02
  demote: 0.3                  # aid: a window of template rises below 0.3 grows the pull back (1/decay), and
                               #   min_scale is its floor (run 14: rises 0.6-0.7 with the pull fell to 0
                               #   within 2 M env steps of its scale passing 0.1, and it never came back)
reward:
  task_blend: retain_rise      # R_rise + α R_cmd (docs/equations.md: Eq. (11) as written pays a squat)
  rise_form: sum               # Eq. (11) as written; from 12 M the product form (aid: the sum form's
                               #   upside-down pike optimum, docs/getup.md), a curriculum on the rise
  collision_after_upright: true
  sigma_lin: 0.25              # unitree_rl_gym's tracking_sigma
  cmd_scale: 1.0               # Table I's tracking weights (0.65, 1.0) ...
  lin_scale: 8.0               # aid: ... with the linear one x8 (5.2): walking instead of standing still
                               #   gains ~3.4 per step on the commands below, ~40 % of standing's value
  yaw_scale: 2.5               # aid: ... and the yaw one x2.5 (2.5, half the linear; unitree_rl_gym's G1 0.5:1)
  track_sq: 0.5                # 0 from 20 M (standing starts only until then); aid: -0.5 α min(|e|^2, 16), e Eq. (15)'s normalized error (slope where the kernels are flat)
  alpha_hold: 0.5              # aid: α gates with its largest value of the last 0.5 s (run 6a, run6a/: a
                               #   lifted foot took α 0.9 -> 0.3, and no standing start stepped by 7 M)
  free_joint_weight: 0.1       # aid: -0.1 sum q^2 over the joints the clips hold at 0 (wrists, ...)
  upper_posture: 0             # aid (off in run 17): -α sum (q - q_bar)^2 over the waist and arms (run 7c: 6.0 rad^2 walking)
  upper_pose: []               # aid: q_bar the default pose (run 11: the authored walks' arms from 5 M)
  upper_velocity: 0            # aid: -w α min(sum qd^2, 400) over the waist and arms; 0.005 from 10 M, 0.01 from 18 M
                               # the clock's rewards (run 12's weights), standing starts only until 20 M:
  gait_contact: 1.0              # aid (unitree_rl_gym's contact, 0.18 of its tracking 1.0; here 0.19
  gait_stance: 0.55            #   of the linear tracking 5.2): a per foot whose contact matches
  gait_offset: 0.5             #   its clock phase, right foot half a cycle behind; gated by alpha
  swing_unload: 1.0              # aid: -a x the swing-phase foot's share of the feet's load
  swing_height: 20.0              # aid (unitree's feet_swing_height, -20): -20 a (dh - 0.08 m)^2 per lifted foot
  swing_target: 0.08
  gait_joint_ref: 4.0            # aid (humanoid-gym's joint_pos, 1.6 against its tracking 1.2; here 0.77 of
  gait_joint_amp: 0.35         #   the linear 5.2): legs near the stance pose, hip/knee/ankle pitch
                               #   bent (-A, 2A, -A) over the swing (docs/parameters.md)
  foot_slip: 0.2                 # aid (unitree's contact_no_vel, -0.2 there): feet in contact do not slide
tpp:
  success: stood               # the school's cells count a rise; from 20 M kept_up (a rise that falls
                               #   again is not a success of the sampler's cell)
policy:
  actor_hidden: [256, 128]
  critic_hidden: [256, 128]
  init_std: 0.5
  privileged_critic: true      # aid: asymmetric actor-critic
ppo:
  lr: 3.0e-4
  clip: 0.2
  gamma: 0.99
  lam: 0.95
  epochs: 4
  minibatches: 4
  entropy_coef: 0.003
  value_coef: 1.0
  max_grad_norm: 1.0
  schedule: fixed              # adaptive from 10 M: lr ÷ 1.5 above 2 × desired_kl, × 1.5 below half (rsl_rl's
  desired_kl: 0.01             #   rule; run 15's fixed 3e-4 ran at a KL of 0.04-0.05 and lost its rises from
                               #   17 M; run 16a, adaptive from step 0, learnt at half the pace)
  gait_bc: 1.0                 # aid (a loss term): standing starts' leg means pulled to the clock's swing
                               #   reference; 0.5 at 10 M, 0.2 at 18 M, 0.1 at 24 M, 0 at 26 M (run 12's per walking sample)
  gait_bc_alpha: false         # every walking sample alike (run 12; the fallen starts have none); α-weighted from 20 M
amp:
  disc_hidden: [128, 64]
  disc_lr: 5.0e-5
  weight_decay: 1.0e-4         # hidden layers
  output_weight_decay: 1.0e-2  # logit layer: keeps Φ graded (docs/recipe.md)
  norm: joint                  # statistics of reference AND policy frames (pinned clip joints)
  policy_joint_vel: difference # the clips' q̇ is a difference of their positions
  input_noise: 0.5             # instance noise in the discriminator updates (normalized units; x1)
  rho: 5.0                     # open: the style reward a visible share of the per-step total (x1)
  gp_samples: both             # gradient penalty on reference and policy windows (x1)
  masked_joints: [waist_yaw, waist_roll, waist_pitch, left_shoulder_roll, left_shoulder_yaw,
                  left_wrist_roll, left_wrist_pitch, left_wrist_yaw, right_shoulder_roll,
                  right_shoulder_yaw, right_wrist_roll, right_wrist_pitch, right_wrist_yaw]
                               # the joints the authored walks hold at one value (x2)
  batch: 256
  updates: 4
  replay_capacity: 32768
command:
  vx: [-0.4, 1.0]              # unitree_rl_gym's G1 samples ±1 in each; a command that standing
  vy: [-0.4, 0.4]              #   cannot track (r_v = exp(-1.0²/0.25) = 0.02 at 1 m/s) makes the
  wz: [-0.6, 0.6]              #   steps pay from the first iteration
  zero_fraction: 0.25          # of the walking starts (env.walking_starts); the school's u = 0
run:
  seed: 83                     # runs 3-16: 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79
  iterations: 24500            # 100 M env steps (4,096 per iteration)
  steps_per_env: 32
  threads: 1
  checkpoint_every: 100
  checkpoint_replay: false     # lean checkpoint: the replay refills after a resume
  log_every: 10
  eval_episodes: 0
  progress: false
schedule:
  # The swing pull and the chatter cost on run 12's schedule per walking sample: the standing starts
  # are half of the env steps here (run 12: 0.95), so each mark is twice run 12's (run 17a, a first
  # attempt on run 12's marks: at 12.6 M the standing starts stood still under 0.25 m/s and fell
  # within 1.1 s at 0.6 m/s, where run 12 walked from 8.6 M)
  - at: 10000000               # 10 M: the pull halved, the chatter costed; PPO's step held to a KL of 0.01
    set: {ppo.gait_bc: 0.5, reward.upper_velocity: 0.005, ppo.schedule: adaptive}
  - at: 12000000               # 12 M: the rise reward's product form (the flat get-up run: rises within 0.8 M)
    set: {reward.rise_form: product}
  - at: 16000000               # 16 M: the evaluator's DR, once each posture is kept up half the time
    until: {success_prone: 0.5, success_supine: 0.5, success_side: 0.5}
    wait_max: 10000000
    set: {env.domain_randomization: true}
  - at: 18000000               # 18 M: the pull 0.2, the chatter cost 0.01
    set: {ppo.gait_bc: 0.2, reward.upper_velocity: 0.01}
  # 20 M: the walking terms for every start, once the rises hold under DR and the walkers stay up
  # (a riser given a command it cannot walk falls: run 13a); the tracking cost's slope ends there
  # (runs 13c, 16: the α-gated upright costs broke the get-up)
  # (the pull, 0.2 by then, weighted by α from here: a rise keeps its own legs)
  - at: 20000000
    until: {success_prone: 0.5, success_supine: 0.5, success_side: 0.5, success_standing: 0.6}
    wait_max: 12000000
    set: {env.walking_starts: all, tpp.success: kept_up, reward.track_sq: 0.0, ppo.gait_bc_alpha: true}
  - at: 24000000               # 24 M: more fallen templates (the evaluator's starts); the pull 0.1
    set: {env.standing_fraction: 0.4, start.clip_fraction: 0.5, ppo.gait_bc: 0.1}
  - at: 26000000               # 26 M: PPO alone
    set: {ppo.gait_bc: 0.0}
  - at: 28000000               # 28 M: slope 10° joins (half the episodes) built at 3° (curriculum aid)
    set: {env.terrains: [flat, slope10], env.slope_scale: 0.3}
  - at: 31000000               # 31 M: 6°
    set: {env.slope_scale: 0.6}
  - at: 34000000               # 34 M: the full 10°
    set: {env.slope_scale: 1.0}
  - at: 37000000               # 37 M: gravel joins
    set: {env.terrains: [flat, gravel, slope10]}
  - at: 40000000               # 40 M: slope 15° joins, both slopes at 2/3 (6.7° and 10°)
    set: {env.terrains: [flat, gravel, slope10, slope15], env.slope_scale: 0.67}
  - at: 44000000               # 44 M: the paper's four terrains
    set: {env.slope_scale: 1.0}
  - at: 60000000               # 60 M: fewer clip starts, more fallen templates
    set: {start.clip_fraction: 0.25}
