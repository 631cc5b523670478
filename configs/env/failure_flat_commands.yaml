# FailureEnv on flat ground with velocity commands: each env follows a drawn (vx, vy, yaw
# rate), a tenth of the draws standing still; o_t is 45 (docs/env.md, "Commands").
include: failure_flat.yaml
task:
  commands:
    enabled: true
reward:
  scales:
    forward_velocity: 0.0       # the command says where to go: command_tracking pays for it
    lateral_velocity: 0.0
    yaw_rate: 0.0
    command_tracking: 1.0       # 1 per second when tracking, as forward_velocity at the target
train:
  jt:
    criterion:
      forward_velocity: 0.15    # m/s: the draws' mean vx is 0.225 (0.25, a tenth standing)
