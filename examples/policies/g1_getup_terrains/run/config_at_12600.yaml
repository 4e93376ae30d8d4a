# unirelo trainer configuration (every key; dotted keys = nesting)
amp.batch: 256
amp.disc_hidden: [128, 64]
amp.disc_lr: 0.0001
amp.gp_weight: -1
amp.replay_capacity: 32768
amp.rho: -1
amp.updates: 4
amp.weight_decay: 0
assist.decay: 0.8
assist.force: 300
assist.full_height: 0.45
assist.min_scale: 0.02
assist.off_height: 0.65
assist.promote: 0.5
assist.rearm: 0
assist.window: 64
command.vx: [0, 0.5]
command.vy: [0, 0]
command.wz: [0, 0]
command.zero_fraction: 0.5
env.action_scale: 0.5
env.backend: "g1"
env.clips_path: ""
env.domain_randomization: true
env.episode_seconds: 10
env.num_envs: 128
env.pushes: false
env.sim_threads: 2
env.standing_fall_reset: true
env.standing_fraction: 0.15
env.templates_path: ""
env.terrains: [flat, gravel, slope10, slope15]
policy.actor_hidden: [256, 128]
policy.critic_hidden: [256, 128]
policy.init_std: 0.5
policy.privileged_critic: true
ppo.clip: 0.2
ppo.desired_kl: 0.01
ppo.entropy_coef: 0.003
ppo.epochs: 4
ppo.gamma: 0.99
ppo.lam: 0.95
ppo.lr: 0.0001
ppo.max_grad_norm: 1
ppo.minibatches: 4
ppo.reward_scale: 0.02
ppo.schedule: "fixed"
ppo.value_coef: 1
reward.collision_after_upright: true
reward.rise_form: "product"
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
start.below_floor: 0.5
start.clip_fraction: 0.5
start.demote: 0.3
start.phase_band: 0.4
start.phase_floor: 0
start.phase_min: 0.85
start.phase_step: 0.05
start.promote: 0.65
start.window: 64
tpp.lambda_i: -1
tpp.lambda_u: -1
tpp.lambda_v: -1
variant: full
