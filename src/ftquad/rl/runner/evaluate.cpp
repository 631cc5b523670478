#include "ftquad/rl/runner/evaluate.h"

#include "ftquad/rl/runner/policy_actor.h"

namespace ftquad::rl {

EpisodeTotals evaluate(const LoadedPolicy& policy, const Config& env_cfg, const FixedEpisodes& o) {
  return run_fixed_episodes(policy_actor(policy), EnvSpec::from_config(env_cfg), o);
}

}  // namespace ftquad::rl
