# [JT] joint training with the 1-D CNN student, steered: FailureEnv on flat ground with
# velocity commands (o_t 45), small scale. results/failure_jt_cnn_commands/ ships one.
include: ../env/failure_flat_commands.yaml
train:
  method: jt
networks:
  adaptor: {kind: cnn}
