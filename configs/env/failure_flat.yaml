# FailureEnv on flat ground: the quickest setting to train and check.
include: failure.yaml
terrain:
  types: [flat]
