#pragma once
// Throughput of the vectorised env against bare mj_step on the same model, measured in one
// run and interleaved in rounds so that machine noise hits both alike.
#include "ftquad/env/vec_env.h"

namespace ftquad {

struct EnvBenchResult {
  double env_steps_per_s = 0;          // control steps of the whole VecEnv per second
  double raw_physics_steps_per_s = 0;  // bare mj_step per second, same threads, similar states
  int decimation = 0, threads = 0, envs = 0;
  double ratio() const { return env_steps_per_s * decimation / raw_physics_steps_per_s; }
};

// Steps `env` with uniform random actions in [-1, 1] (so robots fall, reset and fail) for
// about `seconds` of wall time in total, half of it spent on each side.
EnvBenchResult bench_env(VecEnv& env, int threads, double seconds, unsigned long seed);

}  // namespace ftquad
