# Every key ftquad knows, with its default. Other config files overlay this one, and a key
# that is not here is an error. The defaults are BaseEnv (no failures) on flat ground.
include: robots/a1.yaml

env:
  physics_dt: 0.005        # s (200 Hz)
  decimation: 4            # physics steps per control step (50 Hz policy)
  episode_length_s: 20.0
  history: 50              # H, observations the student sees
  action_clip: 100.0
  termination:
    max_tilt_deg: 60.0
    min_height: 0.15       # m, trunk above the terrain under it
  init:
    joint_noise: 0.15      # rad, uniform offset from the default pose at reset
    xy_jitter: 0.5         # m, uniform offset from the tile centre
    yaw: 0.0               # rad, uniform half-range of the initial heading

obs:
  scales: {q: 1.0, qdot: 0.05, gravity: 1.0, action: 1.0}
  noise: {q: 0.01, qdot: 1.5, gravity: 0.05}   # half-range of uniform noise, before scaling

reward:
  target_velocity: 0.5     # m/s forward
  sigma: 0.25
  air_time_target: 0.5     # s
  clip_negative: true
  scales:
    forward_velocity: 1.0
    lateral_velocity: -1.0
    yaw_rate: -0.5
    vertical_velocity: -2.0
    angular_velocity_xy: -0.05
    joint_acceleration: -2.5e-7
    power: -2.0e-5
    torque: -2.0e-4
    action_rate: -0.01
    collision: -1.0
    feet_air_time: 1.0

randomization:
  enabled: true
  payload_mass: [-0.5, 2.0]     # kg added to the trunk
  payload_com: [-0.05, 0.05]    # m, trunk COM shift in x and in y
  link_mass_scale: [0.9, 1.1]   # every leg link's mass and inertia
  motor_strength: [0.9, 1.1]    # per joint, multiplies the PD torque
  friction: [0.5, 1.25]
  nominal_friction: 1.0         # when randomisation is off

failure:
  enabled: false                # true: FailureEnv
  time: [1.0, 10.0]             # T_f ~ U(T_min, T_max), s
  theta_max: 0.1                # theta_tol ~ N(0, theta_max^2), rad
  count: 1                      # joints failing together
  placement: any                # any | same_leg | across_legs
  free_swing_probability: 0.0   # chance a sampled failure swings free instead of locking
  lock_solref: [0.01, 1.0]      # stiffer than MuJoCo's soft default, so a lock holds
  lock_solimp: [0.95, 0.99, 0.001, 0.5, 2.0]
  schedule: []                  # [{joint: FR_calf, time: 2.0, tolerance: 0.0, kind: lock}, ...]

terrain:
  types: [flat]                 # columns: flat, smooth_slope, rough_slope, discrete, stairs
  levels: 5                     # rows of increasing difficulty
  tile_size: 8.0                # m
  resolution: 0.1               # m
  border: 10.0                  # m of flat ground around the tiles
  platform: 2.0                 # m, flat square at the centre of each tile
  seed: 1
  slope_max_deg: 20.0           # slopes at the top level
  rough_noise: 0.03             # m, half-range of the rough slope's bumps
  discrete: {max_height: 0.15, count: 20, min_size: 0.5, max_size: 2.0}
  stairs: {step_width: 0.31, max_step_height: 0.15}
  height_points:                # 14 x 10 = 140 points in the base's yaw frame, m
    x: [-0.65, -0.55, -0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65]
    y: [-0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45]
