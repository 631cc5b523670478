# The shipped A1 policy's recipe (configs/train/failure_jt_cnn.yaml, results/failure_jt_cnn/)
# under the robot's power guard: an episode ends, as a fall, where the A1 SDK's power
# protection at its default limit, 1 kW, would end the run (docs/learning.md, "Within the
# power guard").
include: failure_jt_cnn.yaml
env:
  termination: {power_limit_w: 1000.0}
train:
  jt: {criterion: {return_share: 0}}
