# The blind teacher of the student's gap study (docs/results/gap.md): a FailureEnv [T] whose
# privileged input holds no height map (its parameters, base velocities and failure flag: 23
# values), at the small scale of `ftquad reproduce` (the paper's three terrains with the level
# curriculum, B = 4M), with the 2026-12-17 rerun's reward (no joint-limits term), so that its
# return divides by the rerun's own [T] B of the same seed. Train it under MuJoCo 2.2.2
# (`make build MUJOCO=2`), the rerun's physics: scripts/gap_train.sh.
include: ../failure_teacher.yaml
terrain:
  types: [smooth_slope, rough_slope, discrete]
  height_map: none
reward:
  scales: {joint_limits: 0.0}
train:
  frames: 4000000
  curriculum: {enabled: true}
