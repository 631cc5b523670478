#pragma once
// Throughput of the vectorised env against bare mj_step on the same model, measured in one
// run and interleaved in rounds so that machine noise hits both alike.
#include <map>
#include <string>
#include <vector>

#include "ftquad/env/vec_env.h"

namespace ftquad {

// Where one physics step's time goes on one terrain type: MuJoCo's own timers (us per step,
// by stage) and what the step had to handle, averaged over the bare replay's steps of the
// envs on that terrain.
struct PhysicsBreakdown {
  std::string terrain;
  long steps = 0;
  std::map<std::string, double> us_per_step;  // step, and its stages (collision, constraint_solver, ...)
  double contacts = 0, constraints = 0, solver_iterations = 0;  // per step
  std::map<std::string, double> contacts_by_pair;               // per step, e.g. "foot-heightfield"
};

struct EnvBenchResult {
  double env_steps_per_s = 0;          // control steps of the whole VecEnv per second
  double raw_physics_steps_per_s = 0;  // bare mj_step per second, same threads, similar states
  int decimation = 0, threads = 0, envs = 0;
  std::vector<PhysicsBreakdown> breakdown;  // one per terrain type of the env
  double ratio() const { return env_steps_per_s * decimation / raw_physics_steps_per_s; }
};

// Steps `env` with uniform random actions in [-1, 1] (so robots fall, reset and fail) for
// about `seconds` of wall time in total, half of it spent on each side; then replays the
// last round once more, on one thread with MuJoCo's timers on, for the breakdown.
EnvBenchResult bench_env(VecEnv& env, int threads, double seconds, unsigned long seed);

}  // namespace ftquad
