# [JT] with the CNN student on the Unitree Go1: FailureEnv on flat ground, small scale,
# as configs/train/failure_jt_cnn.yaml for the A1 with the robot swapped.
include: [../../env/failure_flat.yaml, ../../robots/go1.yaml]
train:
  method: jt
networks:
  adaptor: {kind: cnn}
