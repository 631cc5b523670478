# [JT] joint training (the paper's method) with the 1-D CNN student.
# BaseEnv (no failures), paper scale: the paper's three terrains, networks and frame budget.
include: [../../env/base.yaml, scale.yaml]
train:
  method: jt
networks:
  adaptor: {kind: cnn}
