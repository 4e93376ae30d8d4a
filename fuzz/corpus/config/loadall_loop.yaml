, 1.0]
  vy: [-0.3, 0.3]
  wz: [-0.5, 0.5]
  zero_fraction: 0.2
run:
  seed: 1
  ilrrations: 20000
  steps_per_env: 24
  threads: 2
  checkpoint_every: 500
