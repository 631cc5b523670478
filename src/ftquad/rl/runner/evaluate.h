#pragma once
// The trainer's periodic check: the deployable policy's deterministic actions over episodes of
// one fixed length, the env's run_fixed_episodes (env/episodes.h), which `ftquad eval` runs too.
#include "ftquad/common/config.h"
#include "ftquad/env/episodes.h"
#include "ftquad/rl/checkpoint/checkpoint.h"

namespace ftquad::rl {

// `env_cfg` describes the env (terrain, failures, ...). Throws InputError when the policy's
// inputs do not fit the env.
EpisodeTotals evaluate(const LoadedPolicy& policy, const Config& env_cfg, const FixedEpisodes& o);

}  // namespace ftquad::rl
