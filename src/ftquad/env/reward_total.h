#pragma once
// The total of one step's reward from its terms (each scale x value x dt, as compute_reward
// writes them), with the penalties (the terms of negative scale) weighted by
// `penalty_weight` and clipped at zero when the spec says so. compute_reward is this with
// weight 1; the trainer's penalty curriculum (rl/runner/penalty_curriculum.h) uses less early on.
#include "ftquad/env/reward.h"

namespace ftquad {

float reward_total(const RewardSpec& spec, const float* terms, double penalty_weight);

}  // namespace ftquad
