# unirelo trainer configuration (every key; dotted keys = nesting)
amp.batch: 256
amp.disc_hidden: [128, 64]
amp.disc_lr: 0.0001
amp.gp_weight: -1
amp.replay_capacity: 32768
amp.rho: -1
amp.updates: 4
amp.weight_decay: 0
assist.decay: 0.80000000000000004
assist.force: 200
assist.full_height: 0.45000000000000001
assist.min_scale: 0.02
assist.off_height: 0.65000000000000002
assist.promote: 0.59999999999999998
assist.window: 64
command.vx: [0, 0.5]
command.vy: [0, 0]
command.wz: [0, 0]
command.zero_fraction: 0.5
env.action_scale: 0.5
env.backend: "g1"
env.clips_path: ""
env.domain_randomization: false
env.episode_seconds: 8
env.num_envs: 128
env.sim_threads: 2
env.standing_fall_reset: true
env.standing_fraction: 0.14999999999999999
env.templates_path: ""
env.terrains: [flat]
policy.actor_hidden: [256, 128]
policy.critic_hidden: [256, 128]
policy.init_std: 0.5
policy.privileged_critic: true
ppo.clip: 0.20000000000000001
ppo.desired_kl: 0.01
ppo.entropy_coef: 0.0030000000000000001
ppo.epochs: 4
ppo.gamma: 0.98999999999999999
ppo.lam: 0.94999999999999996
ppo.lr: 0.00029999999999999997
ppo.max_grad_norm: 1
ppo.minibatches: 4
ppo.reward_scale: 0.02
ppo.schedule: "fixed"
ppo.value_coef: 1
reward.collision_after_upright: true
reward.task_blend: "retain_rise"
run.checkpoint_every: 200
run.checkpoint_replay: false
run.eval_episodes: 0
run.iterations: 60000
run.log_every: 10
run.progress: false
run.seed: 1
run.steps_per_env: 32
run.threads: 1
start.clip_fraction: 0.81999999999999995
start.demote: 0.29999999999999999
start.phase_floor: 0
start.phase_min: 0.84999999999999998
start.phase_step: 0.050000000000000003
start.promote: 0.80000000000000004
start.window: 64
tpp.lambda_i: -1
tpp.lambda_u: -1
tpp.lambda_v: -1
variant: full
