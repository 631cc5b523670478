# [SS] separate supervised transfer (RMA) with the TCN student.
# FailureEnv (joint locks), paper scale: the paper's three terrains, networks and frame budgets
# (300M + 300M: --frames 600000000, the total of both phases).
include: [../../env/failure.yaml, scale.yaml]
train:
  method: ss
networks:
  adaptor: {kind: tcn}
