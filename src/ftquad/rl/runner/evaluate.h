#pragma once
// Deterministic evaluation of a deployable policy: one episode per env, all in one VecEnv,
// for a fixed time; falls end an episode, reaching the time counts as survival.
#include "ftquad/common/config.h"
#include "ftquad/rl/checkpoint/checkpoint.h"

namespace ftquad::rl {

struct EvalOptions {
  int episodes = 64;
  double seconds = 20;
  int threads = 1;
  unsigned long seed = 1;
};

struct EvalResult {
  int episodes = 0;
  double seconds = 0;
  double mean_return = 0;
  double forward_velocity = 0;  // m/s, mean over every step any robot was alive
  double survival = 0;          // fraction alive at the end
  double episode_length_s = 0;  // mean time alive
};

// `env_cfg` describes the env (terrain, failures, ...); each episode lasts `seconds`.
// Throws InputError when the policy's inputs do not fit the env.
EvalResult evaluate(const LoadedPolicy& policy, const Config& env_cfg, const EvalOptions& o);

}  // namespace ftquad::rl
