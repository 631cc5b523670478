# [SS] separate supervised transfer (RMA) with the TCN student.
# BaseEnv (no failures), small scale: flat ground, the small networks of defaults.yaml,
# a budget that fits a 2-core machine.
train:
  method: ss
networks:
  adaptor: {kind: tcn}
