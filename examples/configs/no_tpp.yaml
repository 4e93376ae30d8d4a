# UniReLo ablation 'no-tpp' (Sec. IV-D) at the paper's scale: 4096 envs, 50 Hz, 5-frame history,
# PPO lr 3e-4, clip 0.2, GAE lambda 0.95, gamma 0.99 (Sec. IV-A). Values the paper leaves open are
# documented in docs/trainer.md. This is a GPU-cluster-scale run; on a CPU box use main_job.yaml.
variant: no-tpp
env:
  backend: bullet
  num_envs: 4096
  episode_seconds: 10
  terrains: [flat, gravel, slope10, slope15]
  domain_randomization: true
policy:
  actor_hidden: [512, 256, 128]
  critic_hidden: [512, 256, 128]
  init_std: 1.0
ppo:
  lr: 3.0e-4
  clip: 0.2
  gamma: 0.99
  lam: 0.95
  epochs: 5
  minibatches: 4
  entropy_coef: 0.005
  value_coef: 1.0
  max_grad_norm: 1.0
  schedule: fixed
amp:
  disc_hidden: [1024, 512]
  disc_lr: 1.0e-4
  batch: 4096
  updates: 8
  replay_capacity: 1000000
command:
  vx: [-0.5, 1.0]
  vy: [-0.3, 0.3]
  wz: [-0.5, 0.5]
  zero_fraction: 0.2
run:
  seed: 1
  iterations: 20000
  steps_per_env: 24
  threads: 2
  checkpoint_every: 500
