# [T] a teacher: mu + pi trained with PPO on z (privileged information).
# FailureEnv (joint locks), paper scale: the paper's three terrains, networks and frame budgets
# (the half-budget teacher: --frames 300000000).
include: [../../env/failure.yaml, scale.yaml]
train:
  method: teacher
