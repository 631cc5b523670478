# BaseEnv: the paper's rough terrains, no failures.
terrain:
  types: [smooth_slope, rough_slope, discrete]
failure:
  enabled: false
