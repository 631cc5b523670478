# The paper's [SS] as the gap study reads it (docs/results/gap.md): [SS] CNN B/2+B/2 in
# FailureEnv whose phase 2 regresses phi on the teacher's rollouts (behaviour cloning, no
# DAgger: train.ss.rollouts teacher), at the small scale of `ftquad reproduce` with the
# 2026-12-17 rerun's reward, distilling the rerun's own [T] B/2 of the same seed (set
# train.ss.teacher and train.seed: scripts/gap_train.sh), under MuJoCo 2.2.2 as it trained.
include: ../failure_ss_cnn.yaml
terrain:
  types: [smooth_slope, rough_slope, discrete]
reward:
  scales: {joint_limits: 0.0}
train:
  frames: 4000000
  curriculum: {enabled: true}
  ss: {phase1_frames: 2000000, phase2_frames: 2000000, rollouts: teacher}
