#pragma once
// The batched episode runner under every evaluation: one episode per env, each with its
// own spawn tile, failures and end time, run together in one VecEnv (batches of at most
// kMaxBatch envs) with the policy's deterministic actions. Falls end an episode; reaching
// its end time does not count as a fall.
#include <functional>
#include <optional>
#include <vector>

#include "ftquad/env/vec_env.h"
#include "ftquad/rl/checkpoint.h"

namespace ftquad::rl {

struct EpisodeSetup {
  int level = -1, column = -1;           // spawn tile (-1: the env's own draw)
  std::vector<FailureEvent> failures;   // pinned failures (empty: the env's schedule or draw)
  double end_time = 20;                  // s, the last moment of the episode
  std::optional<CommandState> command;   // pinned command (task.commands on; none: the env's draw)
};

struct EpisodeRecord {
  double failure_time = -1;  // s, when the first failure fired or was due (-1: none)
  double fall_time = -1;     // s, -1 while still up at end_time
  double ret = 0;            // return of the episode's steps
  int steps_before = 0, steps_after = 0;           // alive control steps before / from the failure
  double velocity_before = 0, velocity_after = 0;  // m/s, mean forward velocity over those steps
  // Mean |measured - commanded| of vx, vy (m/s, body frame) and the yaw rate (rad/s) over
  // the alive steps before / from the failure (task.commands on; zeros otherwise).
  Command error_before{}, error_after{};
  double heading_drift_deg = 0;  // |heading change| from the failure to the fall or the end
  // Forward velocity (m/s) of every alive step from the failure on, for the stall clock.
  std::vector<float> velocity_trace;
  // Terrain level of the tile under the base (-1: off the tiles) at the failure and at the
  // last alive step; when the base first left the tile it was on at the failure (-1: never).
  int level_at_failure = -1, level_at_end = -1;
  double left_tile_time = -1;
};

// Called after every control step with the env and the time reached (for recording).
using StepObserver = std::function<void(const VecEnv& env, double t)>;

struct EpisodeRunStats {
  int64_t env_steps = 0;  // control steps of all envs, as `ftquad bench env` counts them
  double seconds = 0;     // the stepping loop: acting, env steps, bookkeeping
  double act_seconds = 0, env_seconds = 0;
};

constexpr int kMaxBatch = 4608;

// `spec`'s episode length is replaced so that only end times end an episode; batch b of
// the setups uses seed + b. Throws InputError when the policy does not fit the env.
std::vector<EpisodeRecord> run_episodes(const LoadedPolicy& policy, EnvSpec spec, const std::vector<EpisodeSetup>& setups,
                                        int threads, unsigned long seed, EpisodeRunStats* stats = nullptr,
                                        const StepObserver& observe = {});

// Throws InputError when the policy's inputs do not match what `env` gives.
void check_policy_fits(const LoadedPolicy& policy, const VecEnv& env);

}  // namespace ftquad::rl
