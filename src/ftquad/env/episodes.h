#pragma once
// The batched episode runner under every evaluation: one episode per env, each with its
// own spawn tile, failures and end time, run together in one VecEnv (batches of at most
// kMaxBatch envs) with an actor's actions. Falls end an episode; reaching its end time does
// not count as a fall. What is measured of the episodes is the watcher's (SumsWatcher below,
// eval/episode_record.h); the actions are the actor's (rl/runner/policy_actor.h: a trained policy).
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "ftquad/env/vec_env.h"

namespace ftquad {

struct EpisodeSetup {
  int level = -1, column = -1;          // spawn tile (-1: the env's own draw)
  std::vector<FailureEvent> failures;   // pinned failures (empty: the env's schedule or draw)
  double end_time = 20;                 // s, the last moment of the episode
  std::optional<CommandState> command;  // pinned command (task.commands on; none: the env's draw)
};

// Writes the actions of every env of `env` (num_envs x action_dim, row-major) for its
// current observations. Throws InputError when it cannot act in this env.
using Actor = std::function<void(const VecEnv& env, float* actions)>;

// Called after every control step with the env and the time reached (for recording).
using StepObserver = std::function<void(const VecEnv& env, double t)>;

// What a measurement sees of each episode: `episode` is its index in the setups, `i` its
// env in `env`.
class EpisodeWatcher {
 public:
  virtual ~EpisodeWatcher() = default;
  // After the batch's reset, before its first step.
  virtual void start(const VecEnv& env, int i, size_t episode) = 0;
  // After each control step of a running episode, reaching time t. fell: it fell in this
  // step (its env has already reset); ends: this is its last step (a fall or its end time).
  virtual void step(const VecEnv& env, int i, size_t episode, double t, bool fell, bool ends) = 0;
};

// Whether the control step that ended at t (of length dt) counts as after a failure due at
// failure_time (-1: none): it began at the failure or later.
inline bool step_after_failure(double t, double dt, double failure_time) {
  return failure_time >= 0 && t - dt >= failure_time - 1e-9;
}

// What every measurement of episodes starts from: each episode's return, forward velocity
// and alive steps before and from its first failure, and whether it fell.
struct EpisodeSums {
  double failure_time = -1;  // s, when the first failure fired or was due (-1: none)
  double ret = 0;
  double v_before = 0, v_after = 0;  // m/s, summed over the steps counted below
  int steps_before = 0, steps_after = 0;
  bool fell = false;
  double velocity_before() const { return steps_before ? v_before / steps_before : 0; }
  double velocity_after() const { return steps_after ? v_after / steps_after : 0; }
};

// Keeps the sums of every episode; a measurement that records more builds on it.
class SumsWatcher : public EpisodeWatcher {
 public:
  explicit SumsWatcher(size_t episodes) : sums_(episodes) {}
  void start(const VecEnv& env, int i, size_t episode) override;
  void step(const VecEnv& env, int i, size_t episode, double t, bool fell, bool ends) override;
  const std::vector<EpisodeSums>& sums() const { return sums_; }

 protected:
  // Adds the step to the episode's sums; whether it counts as after the failure.
  bool add(const VecEnv& env, int i, size_t episode, double t, bool fell);
  std::vector<EpisodeSums> sums_;
};

struct EpisodeRunStats {
  int64_t env_steps = 0;  // control steps of all envs, as `ftquad bench env` counts them
  double seconds = 0;     // the stepping loop: acting, env steps, bookkeeping
  double act_seconds = 0, env_seconds = 0;
};

constexpr int kMaxBatch = 4608;

// `spec`'s episode length is replaced so that only end times end an episode; batch b of
// the setups uses seed + b. Throws InputError when there are no setups or the actor cannot act.
void run_episodes(const Actor& act, EnvSpec spec, const std::vector<EpisodeSetup>& setups, int threads,
                  unsigned long seed, EpisodeWatcher& watcher, EpisodeRunStats* stats = nullptr,
                  const StepObserver& observe = {});

// Episodes of one fixed length in the env's own draws (spawn, failures, command): `ftquad
// eval` without --protocol (eval/fixed_length.h) and the trainer's periodic check
// (rl/runner/evaluate.h) both, so that their figures have one definition.
struct FixedEpisodes {
  int episodes = 64;  // one per env, all in one run
  double seconds = 20;
  int threads = 1;
  unsigned long seed = 1;
};

struct EpisodeTotals {
  double mean_return = 0;
  double forward_velocity = 0;  // m/s, mean over every step any robot was alive
  double survival = 0;          // fraction alive at the end
  double episode_length_s = 0;  // mean time alive
};

// Throws InputError when the actor cannot act in `spec`'s env.
EpisodeTotals run_fixed_episodes(const Actor& act, const EnvSpec& spec, const FixedEpisodes& o);

}  // namespace ftquad
