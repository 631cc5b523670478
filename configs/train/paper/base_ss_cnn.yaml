# [SS] separate supervised transfer (RMA) with the 1-D CNN student.
# BaseEnv (no failures), paper scale: the paper's three terrains, networks and frame budgets
# (300M + 300M: --frames 600000000, the total of both phases).
include: [../../env/base.yaml, scale.yaml]
train:
  method: ss
networks:
  adaptor: {kind: cnn}
