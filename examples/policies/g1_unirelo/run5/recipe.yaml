# g1_unirelo — the recipe of the unified policy (run 5): one G1 policy that gets up from prone,
# supine and side, stays up and walks on command on flat, gravel, 10° and 15° slopes. The whole
# run, from random weights, is this file: `unirelo train --config examples/policies/g1_unirelo/config.yaml`.
# Run 5 against run 4b (run4b/config.yaml, docs/recipe.md): a gait clock in the observation with
# unitree_rl_gym's G1 contact and swing-height terms in place of the clock-free gait aids (feet air
# time and single stance never lifted a foot in runs 4a, 4b and experiment x3), a weight-shift cost
# that pays before a foot lifts (run 5a, run5a/: the contact term alone did not), the clock running
# under every command so standing is stepping in place (run 5b, run5b/: still no step), a small slip cost,
# and the terrains later (from 40 M, after the gait), the slopes raised from 3° (env.slope_scale), with
# a lower learning rate.
# The stages are the `schedule:` at the end; a resume (for time) re-derives its stage from the
# checkpoint's env steps, so no key is changed by hand. Every training aid is a named key below,
# off in `unirelo eval`, and listed in docs/recipe.md with its reason.
variant: full
env:
  backend: bullet
  num_envs: 128
  episode_seconds: 10          # Protocol A/B horizon
  terrains: [flat]             # flat; slope 10° from 40 M (3° -> 10° by 46 M), gravel 49 M, slope 15° 52 M
  domain_randomization: true   # the evaluator's default DR, from step 0
  pushes: false                # the evaluator applies none; pushes collapsed the last DR stage
  sim_threads: 2
  standing_fraction: 0.15      # aid: balance and walking data from standing starts
  fall_termination: true       # a fall after being upright ends the episode, unbootstrapped
  action_scale: 0.5            # aid: the get-up poses need |a| ~ 8 at 0.25 (docs/parameters.md)
  gait_clock: true             # aid (unitree_rl_gym G1): [sin, cos] of a 0.8 s phase after the history
  gait_period: 0.8             #   widens the observation to 482
  gait_min_command: -1         # the clock always runs: under a zero command the policy steps in place,
                               #   as unitree_rl_gym's G1 (runs 5a, 5b: a clock only under motion
                               #   commands, and standing starts never lifted a foot by 10-14 M)
start:
  clip_fraction: 0.82          # aid: stage 1: 70 % of all starts on a get-up clip frame (squat first)
  phase_min: 0.85
  phase_floor: 0.0
  phase_step: 0.05
  promote: 0.65               # (runs 4b, 5a at 0.8: 0.43 / 0.73 of the clip starts stayed up at best,
  demote: 0.3                  #   so the lowest phase never left 0.85 and no start came from lying)
  window: 64
  below_floor: 0.1             # aid: lying/sitting clip frames below the floor; 0.5 from 16 M
assist:
  force: 200                   # aid (HoST): upward pull on the torso, decays with success to 0
  full_height: 0.45
  off_height: 0.65
  decay: 0.8
  promote: 0.5
  window: 64
  min_scale: 0.02
reward:
  task_blend: retain_rise      # docs/equations.md: Eq. (11) as written penalizes becoming viable
  rise_form: product           # aid: the sum form's upside-down pike optimum (docs/getup.md)
  collision_after_upright: true
  sigma_lin: 0.25              # balance first (run 1: full walking pressure from step 0 kept
  cmd_scale: 1.0               #   standing starts up 1.5 s at 7 M steps); sharpened at 20 M
  free_joint_weight: 0.1       # aid: -0.1 sum q^2 over the joints the clips hold at 0 (wrists, ...)
  gait_contact: 1.0            # aid (unitree_rl_gym's contact): 1.0 a per foot whose contact matches
  gait_stance: 0.55            #   its clock phase (stance while phase < 0.55, right foot half a cycle
  gait_offset: 0.5             #   behind), while the clock runs; gated by alpha like tracking
  swing_unload: 2.0            # aid: -2 a x the swing-phase foot's share of the feet's load (run 5a:
                               #   contact alone, 0.5 and 1.5, never lifted a foot in 11-14 M)
  swing_height: 10.0           # aid (unitree's feet_swing_height): -10 a (dh - 0.08 m)^2 per lifted foot
  swing_target: 0.08
  foot_slip: 0.2               # aid (unitree's contact_no_vel, -0.2 there): feet in contact do not slide
tpp:
  success: kept_up             # a rise that falls again is not a success of the sampler's cell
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
  schedule: fixed
amp:
  disc_hidden: [128, 64]
  disc_lr: 5.0e-5
  weight_decay: 1.0e-4         # hidden layers
  output_weight_decay: 1.0e-2  # logit layer: keeps Φ graded (docs/recipe.md)
  norm: joint                  # statistics of reference AND policy frames (pinned clip joints)
  policy_joint_vel: difference # the clips' q̇ is a difference of their positions
  input_noise: 0.5             # instance noise in the discriminator updates (normalized units; x1)
  rho: 5.0                     # open: the style reward a visible share of the ~8 per-step total (x1)
  gp_samples: both             # gradient penalty on reference and policy windows (x1)
  masked_joints: [waist_yaw, waist_roll, waist_pitch, left_shoulder_roll, left_shoulder_yaw,
                  left_wrist_roll, left_wrist_pitch, left_wrist_yaw, right_shoulder_roll,
                  right_shoulder_yaw, right_wrist_roll, right_wrist_pitch, right_wrist_yaw]
                               # the joints the authored walks hold at one value (x2)
  batch: 256
  updates: 4
  replay_capacity: 32768
command:
  vx: [0.0, 0.4]               # stage 1; the full ranges from stage 2 (schedule)
  vy: [0.0, 0.0]
  wz: [0.0, 0.0]
  zero_fraction: 0.5           # the command is active from the first step, through the recovery
run:
  seed: 11                     # as run 4 (run 3: 7)
  iterations: 24500            # 100 M env steps (4,096 per iteration)
  steps_per_env: 32
  threads: 1
  checkpoint_every: 100
  checkpoint_replay: false     # lean checkpoint: the replay refills after a resume
  log_every: 10
  eval_episodes: 0
  progress: false
schedule:
  - at: 8000000                # 8 M: walking pays more (sigma_v 0.1, tracking x2), sideways and turning
    set: {reward.sigma_lin: 0.1, reward.cmd_scale: 2.0, command.vx: [0.0, 0.5], command.vy: [-0.1, 0.1], command.wz: [-0.3, 0.3]}
  - at: 16000000               # 16 M: starts from lying (run 2: too few near-standing starts stalled balance)
    set: {start.clip_fraction: 0.5, start.below_floor: 0.5}
  - at: 20000000               # 20 M: full walking pressure (sigma_v 0.05, tracking x3) and ranges
    set: {reward.sigma_lin: 0.05, reward.cmd_scale: 3.0, command.vx: [0.0, 0.6], command.vy: [-0.2, 0.2], command.wz: [-0.4, 0.4], command.zero_fraction: 0.25}
  - at: 40000000               # 40 M: slope 10° joins (half the episodes) built at 3° (curriculum aid),
    set: {env.terrains: [flat, slope10], env.slope_scale: 0.3, ppo.lr: 1.5e-4}  # finer steps (run 4b:
  - at: 43000000               #   the full 10° at 3e-4 cut standing 7.8 -> 3.4 s); 43 M: 6°
    set: {env.slope_scale: 0.6}
  - at: 46000000               # 46 M: the full 10°
    set: {env.slope_scale: 1.0}
  - at: 49000000               # 49 M: gravel joins
    set: {env.terrains: [flat, gravel, slope10]}
  - at: 52000000               # 52 M: slope 15° joins, both slopes at 2/3 (6.7° and 10°), finer steps
    set: {env.terrains: [flat, gravel, slope10, slope15], env.slope_scale: 0.67, ppo.lr: 1.0e-4}
  - at: 56000000               # 56 M: the paper's four terrains
    set: {env.slope_scale: 1.0}
  - at: 64000000               # 64 M: fewer clip starts, more fallen templates; finer steps
    set: {start.clip_fraction: 0.25, ppo.lr: 7.0e-5}
