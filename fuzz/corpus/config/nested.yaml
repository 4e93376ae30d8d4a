ppo:
  lr: 1.0e-3
  epochs: 3
policy.actor_hidden: [64, 32]
command:
  vx: [-0.2, 0.4]
env:
  terrains: [flat, gravel]
run.seed: 7
