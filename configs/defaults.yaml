# Every key ftquad knows, with its default. Other config files overlay this one, and a key
# that is not here is an error. The defaults are BaseEnv (no failures) on flat ground.
include: robots/a1.yaml

env:
  physics_dt: 0.005        # s (200 Hz)
  decimation: 4            # physics steps per control step (50 Hz policy)
  episode_length_s: 20.0
  history: 50              # H, observations the student sees
  action_clip: 100.0
  # MuJoCo 3 and later's own convex collider (on by default there); false: libccd's, which
  # MuJoCo 2.2.2 always uses (it ignores this key). docs/performance.md has the measurement.
  nativeccd: true
  termination:
    max_tilt_deg: 60.0
    min_height: 0.15       # m, trunk above the terrain under it
    # The robot's power guard (the Unitree SDK's PowerProtect, which deploy applies to each
    # state): motor power, sum over the legs of |tau x qdot|, over power_limit_w at more physics
    # steps than power_guard_s holds (net of those under it) ends the episode as a fall, as the
    # guard ends a run on the robot. 0 W: off, the paper's task (docs/learning.md).
    power_limit_w: 0.0
    power_guard_s: 0.01    # the SDK's 5 states at 500 Hz
  init:
    joint_noise: 0.15      # rad, uniform offset from the default pose at reset
    xy_jitter: 0.5         # m, uniform offset from the tile centre
    yaw: 0.0               # rad, uniform half-range of the initial heading
    # s: the robot stands, zero actions held by its PD, for U(0, settle_s) before the first step,
    # as deploy's start-up ramp leaves it; 0: the policy acts from the drop (the paper)
    settle_s: 0.0

# Velocity commands (docs/env.md, "Commands"). Off: the paper's task, forward at
# reward.target_velocity with o_t of 42. On: each env is asked (vx, vy) m/s in the body frame
# and a yaw rate, appended to o_t (45) and to the privileged input; reward.scales.command_tracking
# pays for following it.
task:
  commands:
    enabled: false
    vx: [-0.5, 1.0]             # m/s, uniform per draw
    vy: [-0.3, 0.3]             # m/s
    yaw_rate: [-1.0, 1.0]       # rad/s; in heading mode the clamp of the heading controller
    resample_s: 10.0            # s between draws (and one at every reset)
    # Heading mode (legged_gym's): draw a heading in heading_range (rad, from the heading at
    # the draw) and ask the yaw rate heading_gain x (heading error), clamped to yaw_rate.
    heading: false
    heading_range: [-3.14, 3.14]
    heading_gain: 0.5           # rad/s per rad
    zero_share: 0.1             # share of draws that ask the robot to stand still

obs:
  scales: {q: 1.0, qdot: 0.05, gravity: 1.0, action: 1.0, angular_velocity: 0.25}
  noise: {q: 0.01, qdot: 1.5, gravity: 0.05, angular_velocity: 0.2}   # half-range of uniform noise, before scaling
  # true: o_t ends with the base's angular velocity in the body frame (the IMU's gyroscope,
  # rad/s), which the paper's o_t leaves to the adaptor to infer from the legs' motion
  angular_velocity: false

reward:
  target_velocity: 0.5     # m/s forward
  # The forward term min(vx, v*) - overspeed_slope * max(vx - v*, 0) peaks at the target:
  # speed above it costs from the first iteration, untouched by the penalty curriculum
  # (docs/learning.md). 0: RMA's min(vx, v*), which pays nothing for speed above the target.
  overspeed_slope: 1.0
  air_time_target: 0.5     # s
  # joint_limits costs each rad a joint lies outside the middle 0.9 of its range (legged_gym's
  # soft limit): MuJoCo's joint stops give, the robot's do not (docs/learning.md).
  soft_joint_limit: 0.9
  # command_tracking is 1 - |relative error|, each error over max(|command|, floor): standing
  # when asked at least the floor pays nothing (docs/learning.md, "Tracking a command").
  command_floor: {linear: 0.3, yaw_rate: 0.5}   # m/s, rad/s
  # Clipping the total at 0 keeps a falling, flailing robot from learning that ending the
  # episode early saves penalties; a standstill earns 0 either way (docs/learning.md).
  clip_negative: true
  # Standing still earns ~0: no term pays for staying up except `alive` (off).
  scales:
    forward_velocity: 2.0       # walking at the target earns 1 per second
    lateral_velocity: -4.0      # vy^2 (the old kernel's curvature at the target)
    yaw_rate: -2.0              # wz^2 (the old yaw kernel's curvature at wz = 0)
    vertical_velocity: -2.0
    angular_velocity_xy: -0.05
    joint_acceleration: -2.5e-7
    power: -2.0e-5
    torque: -2.0e-4
    action_rate: -0.01
    collision: -1.0
    feet_air_time: 0.0          # gait shaping, which the paper does without
    command_tracking: 0.0       # task.commands on: 1 per second when tracking (the command presets)
    alive: 0.0                  # an explicit bonus per second alive; 0: the paper's reward has none
    joint_limits: -10.0         # rad outside the soft joint ranges (legged_gym's dof_pos_limits)
    stand_still: 0.0            # task.commands on: rad from the default pose under a zero command (legged_gym's)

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
  softlock_probability: 0.0     # chance a sampled lock is a softlock (PD target clamped); 0: the paper
  lock_solref: [0.01, 1.0]      # stiffer than MuJoCo's soft default, so a lock holds
  lock_solimp: [0.95, 0.99, 0.001, 0.5, 2.0]
  schedule: []                  # [{joint: FR_calf, time: 2.0, tolerance: 0.0, kind: lock}, ...]

terrain:
  types: [flat]                 # columns: flat, smooth_slope, rough_slope, discrete, stairs
  levels: 10                    # rows of increasing difficulty (legged_gym's 10)
  tile_size: 8.0                # m
  resolution: 0.1               # m
  border: 10.0                  # m of flat ground around the tiles
  platform: 2.0                 # m, flat square at the centre of each tile
  # 0: legged_gym's grid, levels along +x. N: each (level, type) a lane of N tiles along +x,
  # robots spawning on its first; the evaluation protocols set it (docs/evaluation.md).
  lane_tiles: 0
  lane_width: 1                 # lanes: tiles across (odd); the evaluation protocols set it
  seed: 1
  slope_max_deg: 20.0           # slopes at the top level (0 at level 0); every other slope tile is a pit
  rough_noise: 0.05             # m, half-range of the rough slope's bumps (legged_gym's +-5 cm)
  # Obstacles rise from min_height at level 0 to max_height at the top (legged_gym's 5 -> 23 cm).
  discrete: {min_height: 0.05, max_height: 0.23, count: 20, min_size: 0.5, max_size: 2.0}
  stairs: {step_width: 0.31, min_step_height: 0.05, max_step_height: 0.21}   # m, level 0 -> top (legged_gym's)
  # What the privileged input's height map reads: sampled (the terrain at height_points),
  # flat (every point as if the ground were flat at its height under the base: a teacher
  # without the terrain it sees, at evaluation) or none (no height map: the blind teacher,
  # privileged input 23 wide; docs/results/gap.md)
  height_map: sampled
  height_points:                # 14 x 10 = 140 points in the base's yaw frame, m
    x: [-0.65, -0.55, -0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65]
    y: [-0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45]

# Networks (the small preset's sizes; configs/train/paper/ holds the paper's).
networks:
  latent: 8                     # D, size of z and z_hat
  encoder: [128, 64]            # mu: privileged information -> z
  policy: [128, 64]             # pi: [o_t, latent] -> joint targets
  critic: [128, 64]             # value of [o_t, privileged information]
  init_std: 1.0                 # initial action standard deviation (learned, state-independent)
  normalize: true               # running mean/std normalisation of o_t and the privileged input
  adaptor:
    kind: cnn                   # phi: cnn (RMA's 1-D CNN) | tcn (dilated causal convolutions)
    embed: 16                   # per-step embedding of o_t before the convolutions
    channels: 16
    cnn: {kernels: [8, 5, 5], strides: [4, 1, 1]}
    # two convolutions per residual block; a receptive field (1 + 2 (kernel - 1) sum of the
    # dilations: 43 steps) inside env.history lets the update share each step's work
    tcn: {kernel: 4, dilations: [1, 2, 4]}

ppo:
  steps_per_env: 24
  epochs: 5
  minibatches: 4
  # env: each minibatch takes whole envs (all their steps), so phi computes an env's
  # overlapping windows once (README, learning page); sample: rsl_rl's random samples.
  minibatch_by: env
  learning_rate: 1.0e-3
  adaptive_lr: true
  desired_kl: 0.01
  lr_range: [1.0e-5, 1.0e-2]
  clip: 0.2
  clip_value: true
  value_coef: 1.0
  entropy_coef: 0.0025          # rsl_rl: 0.01; lower lets the deterministic student walk sooner (README)
  gamma: 0.99
  lambda: 0.95
  max_grad_norm: 1.0
  # > 0: phi's gradient clipped to this norm apart from the rest, so that its adaptation
  # loss no longer scales pi's step (0: all together, rsl_rl's)
  phi_max_grad_norm: 0.0
  # > 0: a minibatch whose KL exceeds this ends the update before its step (0: off)
  kl_stop: 0.0

train:
  method: jt                    # teacher | jt (joint training) | ss (separate supervised)
  envs: 128
  threads: 0                    # 0: every core
  seed: 1
  frames: 2000000               # env steps for teacher and jt runs (all envs together)
  stagger_episodes: true        # random first time limits, so time-outs spread out
  checkpoint_every: 25          # iterations
  progress: auto                # auto | line | plain | off
  # Terrain levels by performance (legged_gym's rule); off: levels drawn at random.
  curriculum:
    enabled: false
    promote_distance: 4.0       # m walked in an episode to move one level up (half a tile)
    demote_fraction: 0.5        # below this fraction of target velocity x episode length: one down
    max_init_level: 5           # first levels drawn from 0..this (legged_gym's max_init_terrain_level)
  # RMA's penalty curriculum: PPO sees the penalties (terms of negative scale) times k, which
  # grows geometrically from `initial` to 1 at end_fraction of the budget; the env's reward,
  # logged returns and evaluations keep them whole (docs/learning.md).
  penalty_curriculum:
    initial: 0.03               # RMA's k_0; 1: no curriculum
    end_fraction: 0.5           # of the frame budget (teacher and jt: train.frames; ss: phase 1)
  # A deterministic check of the deployable policy at checkpoints (0: never), in the
  # training env on fresh seeds; its time is left out of wall_s.
  eval:
    every: 25                   # iterations
    episodes: 16
    seconds: 20.0
    failures: false             # false: failures off, as `ftquad eval --failures off`
  # Joint training: alpha blends z_hat into the policy's latent once the policy controls well.
  jt:
    criterion:                  # all must hold for `hold` iterations in a row
      episode_length_s: 8.0     # mean length of the episodes that ended
      forward_velocity: 0.3     # m/s, mean over the iteration's steps
      # mean return of the episodes that ended, as a share of an episode walking at the
      # target with no penalty (forward scale x target velocity x episode length); 0: off.
      # 0.1 (2 of 20 over a 20 s episode): where the 2026-12-17 rerun's first FailureEnv
      # [T] B had found its walk. Over that rerun's three seeds per env it led the fixed ramp
      # alone (+0.035 of the teacher's return, [-0.028, +0.098]) and its students walk
      # 0.40-0.45 m/s, against 0.38-0.41 (docs/results/README.md)
      return_share: 0.1
      hold: 5
    # iterations: alpha 0 -> 1 over ramp_iterations after the criterion | budget: to
    # ramp_end_fraction x B. The fixed ramp led over six seed pairs of the 2026-12-17 rerun
    # (+0.033 of the teacher's return, 95 % interval [-0.052, +0.117]: docs/results/rerun)
    ramp: iterations
    ramp_end_fraction: 0.5      # budget ramp: alpha reaches 1 at this fraction of the frame budget B
    ramp_iterations: 40         # iterations ramp: alpha 0 -> 1 over this many iterations
    beta: [1.0, 0.1]            # adaptation-loss weight before the ramp -> after it
    adaptation_moves_mu: false  # false: ||z - z_hat||^2 trains phi only (z is a fixed target)
    # Regularized online adaptation (Fu et al., extreme-parkour): the loss gains
    # weight x ||z - sg(z_hat)||^2, mu pulled toward what phi can estimate, the weight rising
    # from 0 at the start to `weight` at ramp_end_fraction of B (0: off). On since the gap
    # study: three seeds per env at B = 4M, paired by seed, it led the recipe without it in
    # both, +0.026 of the teacher's return in FailureEnv ([-0.505, +0.556]) and +0.105 in
    # BaseEnv ([+0.008, +0.202]) (docs/results/gap.md)
    regularization: {weight: 0.1, ramp_end_fraction: 0.5}
    # > 0: every this many iterations a rollout driven by the student (z_hat) on which phi
    # alone is regressed on z, as [SS]'s phase 2 (DAgger inside [JT]); its frames count
    dagger_every: 0
    # a [T] run's checkpoint to start from ("": none): [JT] goes on from its frames, mu, pi,
    # critic, normalisers, optimiser state, learning rate and terrain levels
    teacher: ""
  # Separate supervised: phase 1 trains mu + pi with PPO on z, phase 2 trains phi alone.
  ss:
    phase1_frames: 1500000
    phase2_frames: 1500000
    teacher: ""                 # a [T] run's checkpoint to take as phase 1 ("": train it here)
    learning_rate: 1.0e-3
    epochs: 5
    minibatches: 4
    # Who drives phase 2's rollouts: student (phi's z_hat, RMA's: phi learns on the states it
    # leads to, as DAgger) or teacher (mu's z: behaviour cloning on the teacher's states)
    rollouts: student

# The Unitree A1's low-level interface: `ftquad deploy --robot unitree-a1://HOST[:PORT]` and
# `ftquad simrobot --protocol unitree-a1` (docs/deploy.md, "On a real A1").
unitree_a1:
  rate_hz: 500                  # send loop: one command and one state per 2 ms, as the SDK's examples
  foot_force_threshold: 20      # footForce reading over which a foot is in contact (calibrate: docs/deploy.md)
  power_factor: 10              # power protection's limit: 1000 W x factor / 10 (the SDK's factor, 1-10)
  damping_kd: 3.0               # N m s / rad of the damping command (Kp 0, zero velocity target)
  local_port: 8080              # the computer's port (the SDK's); 0: any free port
  start_on_remote: false        # true: after the ramp, hold the default pose until the remote's L2 + A

# The Unitree Go2's low level over DDS: `ftquad deploy --robot unitree-go2://IFACE` and `ftquad
# simrobot --protocol unitree-go2` (docs/deploy.md, "The Go2" and "On a real Go2").
unitree_go2:
  domain: 0                     # DDS domain id (the robot's: 0), within 0-232
  rate_hz: 500                  # send loop: one rt/lowcmd per 2 ms, as rt/lowstate comes and the SDK's examples send
  foot_force_threshold: 20      # foot_force reading over which a foot is in contact (calibrate as the A1's)
  power_limit_w: 1000           # power protection (the A1 SDK's rule and limit; no Go2 figure published)
  damping_kd: 3.0               # N m s / rad of the damping command (Kp 0, zero velocity target)
  check_level_flag: true        # refuse states whose level_flag is not 0xFF (false: a robot whose states differ)
  watch_s: 0.5                  # after the first state, s to watch rt/lowcmd for another publisher before sending
  start_on_remote: false        # true: after the ramp, hold the default pose until the remote's L2 + A
