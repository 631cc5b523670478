# [JT] with the CNN student on the Unitree Go2: FailureEnv on the paper's three terrains
# (smooth slope, rough slope, discrete) with the level curriculum, small scale: the small
# reproduction's recipe for configs/train/failure_jt_cnn.yaml (ftquad reproduce --scale
# small) with the robot swapped. The Go1's preset trained on flat ground only. Under the
# robot's power guard at deploy's limit for the Go2, 1 kW (unitree_go2.power_limit_w: Unitree
# publishes no Go2 figure, so the A1 SDK's): an episode ends where the guard would end the run.
# Each episode starts from a robot that has stood for up to 2 s, as deploy's start-up ramp
# leaves it: under the Go2's soft stance (it settles to 0.24 m) a policy that only ever
# started from the drop fell within a second of deploy's ramp (results/go2_failure_jt_cnn/).
include: [../../env/failure.yaml, ../../robots/go2.yaml]
train:
  method: jt
  frames: 4000000
  curriculum: {enabled: true}
env:
  termination: {power_limit_w: 1000.0}
  init: {settle_s: 2.0}
networks:
  adaptor: {kind: cnn}
