# The README's main job: a short CPU training on flat ground with the shipped clips and templates,
# small networks and few envs; ~4-7 minutes of training on 2 cores (scripts/main_job.sh).
# It demonstrates measured learning (untrained vs trained return, alpha and seconds upright from
# standing starts in results/summary.json), not a converged recovery policy: three quarters of the
# episodes start standing and a fallen standing start is cut (curriculum aids, docs/trainer.md).
variant: full
env:
  backend: bullet
  num_envs: 32
  episode_seconds: 4
  terrains: [flat]
  domain_randomization: false
  sim_threads: 2
  standing_fraction: 0.75  # three quarters of the episodes start standing (balance curriculum; docs/trainer.md)
  standing_fall_reset: true  # a fallen standing start ends as a bootstrapped truncation
reward:
  task_blend: retain_rise  # R_rise + alpha R_cmd instead of Eq. (11)'s (1-alpha) R_rise + alpha R_cmd (docs/equations.md)
policy:
  actor_hidden: [128, 64]
  critic_hidden: [128, 64]
  init_std: 0.5
ppo:
  lr: 3.0e-4
  clip: 0.2
  gamma: 0.99
  lam: 0.95
  epochs: 4
  minibatches: 4
  entropy_coef: 0.002
  value_coef: 1.0
  max_grad_norm: 1.0
  schedule: fixed
  desired_kl: 0.01
amp:
  disc_hidden: [128, 64]
  disc_lr: 3.0e-4
  batch: 256
  updates: 4
  replay_capacity: 8192
command:
  vx: [0.0, 0.5]
  vy: [0.0, 0.0]
  wz: [0.0, 0.0]
  zero_fraction: 0.5
run:
  seed: 1
  iterations: 500
  steps_per_env: 32
  threads: 1          # torch intra-op threads: 1 is fastest for these small networks
  checkpoint_every: 50
  eval_episodes: 1
