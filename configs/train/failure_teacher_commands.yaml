# [T] a teacher (mu + pi with PPO on z), steered: FailureEnv on flat ground with velocity
# commands (o_t 45), small scale.
include: ../env/failure_flat_commands.yaml
train:
  method: teacher
