#pragma once
// `ftquad eval` without --protocol: an agent's deterministic actions over episodes of one
// fixed length in its training env (or another config's), terrain and failures as given.
// The figures are the env's run_fixed_episodes, which the trainer's periodic check runs too.
#include <nlohmann/json.hpp>

#include <string>

#include "ftquad/common/config.h"
#include "ftquad/env/episodes.h"
#include "ftquad/eval/agent.h"

namespace ftquad::eval {

struct FixedLengthOptions {
  FixedEpisodes run;
  std::string terrain;   // the one tile type to run on ("": the config's)
  std::string failures;  // on | off ("": the config's)
};

// {checkpoint, policy, terrain, failures, episodes, seconds, seed} and the figures
// (mean_return, forward_velocity, survival, episode_length_s). Throws InputError for bad
// options or an agent that does not fit the env.
nlohmann::json run_fixed_length(const EvaluatedAgent& agent, const std::string& checkpoint, Config cfg,
                                const FixedLengthOptions& o);

}  // namespace ftquad::eval
