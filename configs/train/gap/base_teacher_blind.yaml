# The blind teacher of the gap study in BaseEnv: as failure_teacher_blind.yaml without failures.
include: failure_teacher_blind.yaml
failure:
  enabled: false
