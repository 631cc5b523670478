# FailureEnv: BaseEnv plus one joint lock per episode at a random time, joint and tolerance.
include: base.yaml
failure:
  enabled: true
