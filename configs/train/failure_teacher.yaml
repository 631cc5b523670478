# [T] a teacher: mu + pi trained with PPO on z (privileged information).
# FailureEnv (joint locks), small scale: flat ground, the small networks of defaults.yaml,
# a budget that fits a 2-core machine.
include: ../env/failure_flat.yaml
train:
  method: teacher
