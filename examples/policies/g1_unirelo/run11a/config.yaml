# unirelo trainer configuration (every key; dotted keys = nesting)
amp.batch: 256
amp.disc_hidden: [128, 64]
amp.disc_lr: 5e-05
amp.gp_samples: "both"
amp.gp_weight: -1
amp.input_noise: 0.5
amp.masked_joints: [waist_yaw, waist_roll, waist_pitch, left_shoulder_roll, left_shoulder_yaw, left_wrist_roll, left_wrist_pitch, left_wrist_yaw, right_shoulder_roll, right_shoulder_yaw, right_wrist_roll, right_wrist_pitch, right_wrist_yaw]
amp.norm: "joint"
amp.output_weight_decay: 0.01
amp.policy_joint_vel: "difference"
amp.replay_capacity: 32768
amp.rho: 5
amp.updates: 4
amp.weight_decay: 0.0001
assist.decay: 0.8
assist.force: 300
assist.full_height: 0.45
assist.min_scale: 0.02
assist.off_height: 0.65
assist.promote: 0.5
assist.rearm: 0
assist.window: 64
command.vx: [-0.4, 1]
command.vy: [-0.4, 0.4]
command.wz: [-0.6, 0.6]
command.zero_fraction: 0.25
env.action_scale: 0.5
env.backend: "bullet"
env.clips_path: "examples/data/motions_own/manifest.txt"
env.domain_randomization: true
env.episode_seconds: 10
env.fall_termination: true
env.gait_clock: true
env.gait_feedforward: 0
env.gait_min_command: -1
env.gait_period: 0.8
env.num_envs: 128
env.pushes: false
env.sim_threads: 2
env.slope_scale: 1
env.standing_fall_reset: false
env.standing_fraction: 0.75
env.templates_path: ""
env.terrains: [flat]
policy.actor_hidden: [256, 128]
policy.critic_hidden: [256, 128]
policy.init_std: 0.5
policy.privileged_critic: true
ppo.clip: 0.2
ppo.desired_kl: 0.01
ppo.entropy_coef: 0.003
ppo.epochs: 4
ppo.gait_bc: 1
ppo.gait_bc_alpha: false
ppo.gamma: 0.99
ppo.lam: 0.95
ppo.lr: 0.0003
ppo.max_grad_norm: 1
ppo.minibatch_parts: 2
ppo.minibatches: 4
ppo.reward_scale: 0.02
ppo.schedule: "fixed"
ppo.value_coef: 1
reward.air_time_target: 0.4
reward.alpha_hold: 0.5
reward.cmd_scale: 1
reward.collision_after_upright: true
reward.feet_air_time: 0
reward.foot_slip: 0.2
reward.free_joint_weight: 0.1
reward.gait_contact: 1
reward.gait_joint_amp: 0.35
reward.gait_joint_ref: 4
reward.gait_offset: 0.5
reward.gait_stance: 0.55
reward.gait_stance_pose: [-0.37, 0.87, -0.52]
reward.lin_scale: 8
reward.rise_form: "product"
reward.sigma_lin: 0.25
reward.sigma_yaw: 0.25
reward.single_stance: 0
reward.swing_height: 20
reward.swing_target: 0.08
reward.swing_unload: 1
reward.task_blend: "retain_rise"
reward.track_sq: 0.5
reward.upper_pose: [0, 0, 0, 0.2, 0.2, 0, 1.2, 0, 0, 0, 0.2, -0.2, 0, 1.2, 0, 0, 0]
reward.upper_posture: 1
reward.upper_velocity: 0.01
reward.yaw_scale: 2.5
run.checkpoint_every: 100
run.checkpoint_replay: false
run.eval_episodes: 0
run.iterations: 24500
run.log_every: 10
run.progress: false
run.seed: 41
run.steps_per_env: 32
run.threads: 1
start.below_floor: 0.5
start.clip_fraction: 0.82
start.demote: 0.3
start.phase_band: 1
start.phase_floor: 0
start.phase_min: 0.85
start.phase_step: 0.05
start.promote: 0.65
start.window: 64
tpp.lambda_i: -1
tpp.lambda_u: -1
tpp.lambda_v: -1
tpp.success: "kept_up"
variant: full
schedule: [{at: 5000000, set: {ppo.gait_bc: 0.5}}, {at: 9000000, set: {ppo.gait_bc: 0.2}}, {at: 12000000, set: {ppo.gait_bc: 0.1}}, {at: 15000000, set: {ppo.gait_bc: 0.0}}, {at: 16000000, set: {env.standing_fraction: 0.5}}, {at: 26000000, set: {env.standing_fraction: 0.3, start.clip_fraction: 0.5}}, {at: 36000000, set: {env.terrains: [flat, slope10], env.slope_scale: 0.3, ppo.lr: 1.5e-4}}, {at: 39000000, set: {env.slope_scale: 0.6}}, {at: 42000000, set: {env.slope_scale: 1.0}}, {at: 45000000, set: {env.terrains: [flat, gravel, slope10]}}, {at: 48000000, set: {env.terrains: [flat, gravel, slope10, slope15], env.slope_scale: 0.67, ppo.lr: 1.0e-4}}, {at: 52000000, set: {env.slope_scale: 1.0}}, {at: 66000000, set: {start.clip_fraction: 0.25, ppo.lr: 7.0e-5}}]
