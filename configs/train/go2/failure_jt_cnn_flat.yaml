# [JT] with the CNN student on the Unitree Go2, FailureEnv on flat ground: the A1's shipped
# recipe (configs/train/failure_jt_cnn.yaml) with the robot swapped, under the Go2's power
# guard and from a settled stand, as configs/train/go2/failure_jt_cnn.yaml (its terrains
# aside) explains.
include: [../../env/failure_flat.yaml, ../../robots/go2.yaml]
train:
  method: jt
  frames: 6000000
env:
  termination: {power_limit_w: 1000.0}
  init: {settle_s: 2.0}
networks:
  adaptor: {kind: cnn}
