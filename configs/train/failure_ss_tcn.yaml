# [SS] separate supervised transfer (RMA) with the TCN student.
# FailureEnv (joint locks), small scale: flat ground, the small networks of defaults.yaml,
# a budget that fits a 2-core machine.
include: ../env/failure_flat.yaml
train:
  method: ss
networks:
  adaptor: {kind: tcn}
