# [JT] joint training (the paper's method) with the TCN student.
# BaseEnv (no failures), small scale: flat ground, the small networks of defaults.yaml,
# a budget that fits a 2-core machine.
train:
  method: jt
networks:
  adaptor: {kind: tcn}
