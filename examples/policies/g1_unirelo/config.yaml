# g1_unirelo — the recipe of the unified policy (run 4b): one G1 policy that gets up from prone,
# supine and side, stays up and walks on command on flat, gravel, 10° and 15° slopes. The whole
# run, from random weights, is this file: `unirelo train --config examples/policies/g1_unirelo/config.yaml`.
# Run 4 against run 3 (run3/config.yaml, docs/recipe.md): the evaluator's DR from step 0 (run 3's DR
# stage at 28 M cost a third of its standing time), gait aids (feet air time, single stance) from step 0, walking
# pressure in three steps, the terrains one at a time, and the prior keys of experiments x1/x2.
# The stages are the `schedule:` at the end; a resume (for time) re-derives its stage from the
# checkpoint's env steps, so no key is changed by hand. Every training aid is a named key below,
# off in `unirelo eval`, and listed in docs/recipe.md with its reason.
variant: full
env:
  backend: bullet
  num_envs: 128
  episode_seconds: 10          # Protocol A/B horizon
  terrains: [flat]             # flat; slope 10° from 24 M, gravel 30 M, slope 15° 36 M (schedule)
  domain_randomization: true   # the evaluator's default DR, from step 0
  pushes: false                # the evaluator applies none; pushes collapsed the last DR stage
  sim_threads: 2
  standing_fraction: 0.15      # aid: balance and walking data from standing starts
  fall_termination: true       # a fall after being upright ends the episode, unbootstrapped
  action_scale: 0.5            # aid: the get-up poses need |a| ~ 8 at 0.25 (docs/parameters.md)
start:
  clip_fraction: 0.82          # aid: stage 1: 70 % of all starts on a get-up clip frame (squat first)
  phase_min: 0.85
  phase_floor: 0.0
  phase_step: 0.05
  promote: 0.8
  demote: 0.3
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
  feet_air_time: 5.0           # aid (legged_gym): a touchdown pays 5 a (t_air - 0.4 s) under a command
  air_time_target: 0.4         #   (docs/parameters.md); gated by alpha, so a lying robot earns none
  single_stance: 0.5           # aid (legged_gym's no_fly): 0.5 a per step on one foot under a command
                               #   (run 4a: feet air time alone, the robot stood still at 12.9 M)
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
  seed: 11                     # run 3: 7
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
  - at: 24000000               # 24 M: slope 10° joins (half the episodes), TPP over its cells
    set: {env.terrains: [flat, slope10], ppo.lr: 2.0e-4}
  - at: 30000000               # 30 M: gravel joins
    set: {env.terrains: [flat, gravel, slope10]}
  - at: 36000000               # 36 M: slope 15°: all four terrains
    set: {env.terrains: [flat, gravel, slope10, slope15], ppo.lr: 1.5e-4}
  - at: 64000000               # 64 M: fewer clip starts, more fallen templates; finer steps
    set: {start.clip_fraction: 0.25, ppo.lr: 1.0e-4}
