robot:
  model: ${FTQUAD_ROOT}/assets/robots/go2/go2.xml
  joints: [FR_hip, FR_thigh, FR_calf, FL_hip, FL_thigh, FL_calf, RR_hip, RR_thigh, RR_calf, RL_hip, RL_thigh, RL_calf]
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]
  trunk: trunk
  termination_bodies: [trunk, FR_hip, FL_hip, RR_hip, RL_hip, FR_thigh, FL_thigh, RR_thigh, RL_thigh]
  collision_bodies: [FR_thigh, FL_thigh, RR_thigh, RL_thigh, FR_calf, FL_calf, RR_calf, RL_calf]
  default_pose: [-0.1, 0.8, -1.5, 0.1, 0.8, -1.5, -0.1, 1.0, -1.5, 0.1, 1.0, -1.5]
  torque_limits: [23.7, 23.7, 45.43, 23.7, 23.7, 45.43, 23.7, 23.7, 45.43, 23.7, 23.7, 45.43]
  kp: 20.0
  kd: 0.5
  action_scale: 0.25
  spawn_height: 0.36
env:
  physics_dt: 0.005
  decimation: 4
  episode_length_s: 20.0
  history: 50
  action_clip: 100.0
  nativeccd: true
  termination:
    max_tilt_deg: 60.0
    min_height: 0.15
    power_limit_w: 1000.0
    power_guard_s: 0.01
  init:
    joint_noise: 0.15
    xy_jitter: 0.5
    yaw: 0.0
    settle_s: 2.0
task:
  commands:
    enabled: false
    vx: [-0.5, 1.0]
    vy: [-0.3, 0.3]
    yaw_rate: [-1.0, 1.0]
    resample_s: 10.0
    heading: false
    heading_range: [-3.14, 3.14]
    heading_gain: 0.5
    zero_share: 0.1
obs:
  scales: {q: 1.0, qdot: 0.05, gravity: 1.0, action: 1.0, angular_velocity: 0.25}
  noise: {q: 0.01, qdot: 1.5, gravity: 0.05, angular_velocity: 0.2}
  angular_velocity: false
reward:
  target_velocity: 0.5
  overspeed_slope: 1.0
  air_time_target: 0.5
  soft_joint_limit: 0.9
  command_floor: {linear: 0.3, yaw_rate: 0.5}
  clip_negative: true
  scales:
    forward_velocity: 2.0
    lateral_velocity: -4.0
    yaw_rate: -2.0
    vertical_velocity: -2.0
    angular_velocity_xy: -0.05
    joint_acceleration: -2.5e-7
    power: -2.0e-5
    torque: -2.0e-4
    action_rate: -0.01
    collision: -1.0
    feet_air_time: 0.0
    command_tracking: 0.0
    alive: 0.0
    joint_limits: -10.0
    stand_still: 0.0
randomization:
  enabled: true
  payload_mass: [-0.5, 2.0]
  payload_com: [-0.05, 0.05]
  link_mass_scale: [0.9, 1.1]
  motor_strength: [0.9, 1.1]
  friction: [0.5, 1.25]
  nominal_friction: 1.0
failure:
  enabled: true
  time: [1.0, 10.0]
  theta_max: 0.1
  count: 1
  placement: any
  free_swing_probability: 0.0
  softlock_probability: 0.0
  lock_solref: [0.01, 1.0]
  lock_solimp: [0.95, 0.99, 0.001, 0.5, 2.0]
  schedule: []
terrain:
  types: [flat]
  levels: 10
  tile_size: 8.0
  resolution: 0.1
  border: 10.0
  platform: 2.0
  lane_tiles: 0
  lane_width: 1
  seed: 1
  slope_max_deg: 20.0
  rough_noise: 0.05
  discrete: {min_height: 0.05, max_height: 0.23, count: 20, min_size: 0.5, max_size: 2.0}
  stairs: {step_width: 0.31, min_step_height: 0.05, max_step_height: 0.21}
  height_map: sampled
  height_points:
    x: [-0.65, -0.55, -0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65]
    y: [-0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45]
networks:
  latent: 8
  encoder: [128, 64]
  policy: [128, 64]
  critic: [128, 64]
  init_std: 1.0
  normalize: true
  adaptor:
    kind: cnn
    embed: 16
    channels: 16
    cnn: {kernels: [8, 5, 5], strides: [4, 1, 1]}
    tcn: {kernel: 4, dilations: [1, 2, 4]}
ppo:
  steps_per_env: 24
  epochs: 5
  minibatches: 4
  minibatch_by: env
  learning_rate: 1.0e-3
  adaptive_lr: true
  desired_kl: 0.01
  lr_range: [1.0e-5, 1.0e-2]
  clip: 0.2
  clip_value: true
  value_coef: 1.0
  entropy_coef: 0.0025
  gamma: 0.99
  lambda: 0.95
  max_grad_norm: 1.0
  phi_max_grad_norm: 0.0
  kl_stop: 0.0
train:
  method: jt
  envs: 128
  threads: 1
  seed: 2
  frames: 6000000
  stagger_episodes: true
  checkpoint_every: 25
  progress: off
  curriculum:
    enabled: false
    promote_distance: 4.0
    demote_fraction: 0.5
    max_init_level: 5
  penalty_curriculum:
    initial: 0.03
    end_fraction: 0.5
  eval:
    every: 25
    episodes: 16
    seconds: 20.0
    failures: false
  jt:
    criterion:
      episode_length_s: 8.0
      forward_velocity: 0.3
      return_share: 0.1
      hold: 5
    ramp: iterations
    ramp_end_fraction: 0.5
    ramp_iterations: 40
    beta: [1.0, 0.1]
    adaptation_moves_mu: false
    regularization: {weight: 0.0, ramp_end_fraction: 0.5}
    dagger_every: 0
    teacher: ""
  ss:
    phase1_frames: 1500000
    phase2_frames: 1500000
    teacher: ""
    learning_rate: 1.0e-3
    epochs: 5
    minibatches: 4
    rollouts: student
unitree_a1:
  rate_hz: 500
  foot_force_threshold: 20
  power_factor: 10
  damping_kd: 3.0
  local_port: 8080
  start_on_remote: false
unitree_go2:
  domain: 0
  rate_hz: 500
  foot_force_threshold: 20
  power_limit_w: 1000
  damping_kd: 3.0
  check_level_flag: true
  watch_s: 0.5
  start_on_remote: false
