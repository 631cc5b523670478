# The paper's scale (its section III-A): mu [512, 256, 128] and pi [256, 128] with ELU,
# D = 8; RMA's CNN adaptor sizes; 2 x 4096 envs; [T] and [JT] 600M frames, [SS]
# 600M + 600M, with a terrain curriculum. The critic takes rsl_rl's default [512, 256, 128], PPO its entropy bonus.
networks:
  encoder: [512, 256, 128]
  policy: [256, 128]
  critic: [512, 256, 128]
  adaptor:
    embed: 32
    channels: 32
ppo:
  entropy_coef: 0.01            # rsl_rl's
train:
  envs: 8192
  frames: 600000000
  checkpoint_every: 100
  curriculum: {enabled: true}
  ss:
    phase1_frames: 600000000
    phase2_frames: 600000000
