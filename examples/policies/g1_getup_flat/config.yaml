# The long get-up run on flat ground (docs/getup.md): the full method (three gated AMP branches,
# TCG, TPP) plus the named training aids below, each off in `unirelo eval` and disclosed in the
# results. Stage 1 question: do squat starts (clip phase >= 0.85) reach >= 80 % success within
# ~10 M env steps? The phase curriculum then lowers the start toward lying as success holds.
variant: full
env:
  backend: g1
  num_envs: 128
  episode_seconds: 8          # a get-up takes 4-6 s in the clips, plus the 0.5 s hold
  terrains: [flat]
  domain_randomization: false # stage 1-3 on the nominal model; DR is switched on before the final stage
  sim_threads: 2
  standing_fraction: 0.15     # balance data (aid)
  standing_fall_reset: true   # aid: a fallen standing start ends as a truncation
  action_scale: 0.5           # aid: the get-up poses need |a| ~ 8 at 0.25 (docs/parameters.md)
start:
  clip_fraction: 0.82         # aid: 0.85 x 0.82 = 70 % of the episodes start from a get-up clip frame
  phase_min: 0.85             # squat
  phase_floor: 0.0
  phase_step: 0.05
  promote: 0.8
  demote: 0.3
  window: 64
assist:
  force: 200                  # aid (HoST): ~60 % of the G1's weight, upward on the torso
  full_height: 0.45
  off_height: 0.65
  decay: 0.8
  promote: 0.6
  window: 64
  min_scale: 0.02
reward:
  task_blend: retain_rise     # docs/equations.md: Eq. (11) as written penalizes becoming viable
  collision_after_upright: true
policy:
  actor_hidden: [256, 128]
  critic_hidden: [256, 128]   # 512-256-128 in the paper; sized for 2 CPU cores
  init_std: 0.5
  privileged_critic: true     # aid: asymmetric actor-critic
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
  schedule: fixed             # paper's 3e-4; the adaptive schedule (KL 0.01) drove the lr to its 1e-5
  desired_kl: 0.01            # floor within 300 iterations with the 480-input history (docs/getup.md)
amp:
  disc_hidden: [128, 64]
  disc_lr: 1.0e-4
  batch: 256
  updates: 4
  replay_capacity: 32768
command:
  vx: [0.0, 0.5]
  vy: [0.0, 0.0]
  wz: [0.0, 0.0]
  zero_fraction: 0.5
run:
  seed: 1
  iterations: 60000
  steps_per_env: 32
  threads: 1
  checkpoint_every: 200
  checkpoint_replay: false    # lean checkpoint: the replay buffer is refilled after resume
  log_every: 10
  eval_episodes: 0
  progress: false
