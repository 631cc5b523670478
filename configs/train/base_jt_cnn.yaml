# [JT] joint training (the paper's method) with the 1-D CNN student, and regularized online
# adaptation (defaults.yaml's train.jt.regularization, on since the gap study).
# BaseEnv (no failures), small scale: flat ground, the small networks of defaults.yaml,
# a budget that fits a 2-core machine.
train:
  method: jt
networks:
  adaptor: {kind: cnn}
