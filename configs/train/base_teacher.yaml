# [T] a teacher: mu + pi trained with PPO on z (privileged information).
# BaseEnv (no failures), small scale: flat ground, the small networks of defaults.yaml,
# a budget that fits a 2-core machine.
train:
  method: teacher
