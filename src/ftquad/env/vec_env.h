#pragma once
// VecEnv: N locomotion envs (BaseEnv or FailureEnv, by failure.enabled) stepped on a thread
// pool, with results in contiguous float buffers a learner can wrap without copying.
// Envs auto-reset: after a step, done/timeout/reward describe the step that ended, and the
// observation is already the first of the next episode.
// A fixed seed gives identical results whatever the thread count: each env owns its RNG
// and mjData, and every per-env model value is written before the env steps.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ftquad/common/rng.h"
#include "ftquad/common/thread_pool.h"
#include "ftquad/env/env_config.h"
#include "ftquad/env/scene.h"
#include "ftquad/env/sim_fault.h"
#include "ftquad/robot/power_guard.h"

namespace ftquad {

// The last `length` observations of every env, oldest first: step k of env i is at
// data + i * env_stride + k * step_stride, `dim` floats. Valid until the next step.
struct HistoryView {
  const float* data;
  long env_stride, step_stride;
  int length, dim;
};

class VecEnv {
 public:
  VecEnv(const EnvSpec& spec, int num_envs, int threads, unsigned long seed);

  int num_envs() const { return num_envs_; }
  int obs_dim() const { return obs_dim_; }  // 42; 45 with task.commands, 3 more with obs.angular_velocity
  int privileged_dim() const { return privileged_dim_; }
  int action_dim() const { return kNumJoints; }
  const EnvSpec& spec() const { return spec_; }
  const Scene& scene() const { return scene_; }
  const Terrain& terrain() const { return terrain_; }

  void reset();                     // every env
  void step(const float* actions);  // [N, 12], raw policy outputs
  // Gives each env's current episode a random time limit in [1, max] steps, so time-outs
  // spread over iterations instead of arriving together (later episodes run the full length).
  void stagger_episodes();

  const float* obs() const { return obs_.data(); }                    // [N, obs_dim]
  HistoryView history() const;                                        // [N, H, obs_dim]
  const float* privileged() const { return privileged_.data(); }      // [N, privileged_dim]
  const float* reward() const { return reward_.data(); }              // [N]
  const uint8_t* done() const { return done_.data(); }                // [N] terminated or timed out
  const uint8_t* timeout() const { return timeout_.data(); }          // [N] ended by the time limit only
  const float* reward_terms() const { return reward_terms_.data(); }  // [N, kNumRewardTerms]
  const float* torques() const { return torques_.data(); }            // [N, 12] of the last substep
  // [N] forward velocity of the step just taken (world frame, along the heading), m/s.
  const float* forward_velocity() const { return step_velocity_.data(); }
  // Where done: the return, length (control steps) and mean forward velocity (world frame,
  // along the heading) of the episode that ended.
  const float* episode_return() const { return episode_return_.data(); }
  const int* episode_length() const { return episode_length_.data(); }
  const float* episode_forward_velocity() const { return episode_velocity_.data(); }
  const FailureState& episode_failures(int env) const { return episode_failures_[env]; }
  // Steps that went wrong since construction, by cause, over all envs (each ended its episode).
  SimFaultCounts sim_faults() const;

  const mjData* data(int env) const { return envs_[env].data.get(); }
  const FailureState& failures(int env) const { return envs_[env].failures; }
  // Changes env's current episode (the viewer's keys): one more failure, which fires at its
  // time (at the next step if that is past), or no failures from the next step on.
  void add_failure(int env, const FailureEvent& e);
  void clear_failures(int env) { envs_[env].failures.clear(); }
  const DomainParams& params(int env) const { return envs_[env].params; }
  const std::array<bool, kNumFeet>& contacts(int env) const { return envs_[env].contact; }
  double episode_time(int env) const { return envs_[env].steps * spec_.task.control_dt(); }
  std::array<int, 2> tile(int env) const { return {envs_[env].level, envs_[env].column}; }
  // Pins an env's spawn tile for its next resets (-1 for either: back to the default draw).
  void set_tile(int env, int level, int column);
  // Pins an env's failures for its next resets (empty: back to the spec's schedule or draw).
  void set_failures(int env, const std::vector<FailureEvent>& events) { envs_[env].pinned_failures = events; }
  // The command env `env` is asked to follow now (zeros with task.commands off).
  const Command& command(int env) const { return envs_[env].command.command; }
  // Pins an env's command, from the next step on and at its resets (never resampled),
  // `c.heading` taken as an offset from the heading now and at each reset; nullopt: back
  // to the spec's draws. A command with task.commands off is an InputError.
  void set_command(int env, const std::optional<CommandState>& c);
  // The model values env `env` steps with (for checks that nothing leaks between envs).
  void write_model(int env, mjModel* m) const;

 private:
  struct Env {
    DataPtr data;
    Rng rng;
    DomainParams params;
    FailureState failures;
    int steps = 0, time_limit = 0;
    int level = 0, column = 0, pinned_level = -1, pinned_column = -1;
    std::vector<FailureEvent> pinned_failures;
    CommandState command;
    std::optional<CommandState> pinned_command;
    std::array<float, kNumJoints> last_action{};
    std::array<double, kNumJoints> qdot_prev{};
    std::array<double, kNumFeet> air_time{};
    std::array<bool, kNumFeet> contact{};
    double episode_return = 0, episode_velocity = 0;
    SimFaultCounts faults{};
    PowerGuard power_guard{0, 0};  // a fresh one each episode, set at reset
  };
  struct Effort {
    double power = 0, torque_sq = 0;  // means over the physics substeps
    bool power_stop = false;          // the power guard tripped (env.termination.power_limit_w)
    bool completed = true;            // false: mju_error cut the step short
  };

  void step_env(int i, mjModel* m, const float* action);
  // The physics substeps of one control step, with the PD law at the physics rate.
  Effort simulate(int i, mjModel* m, const float* action);
  // A step that went wrong (a SimFault) earns nothing.
  void clear_reward(int i);
  // Records the end of an episode (and resets the env) where there is one, then observes.
  void finish_step(int i, mjModel* m, bool fell, bool timed_out);
  void reset_env(int i, mjModel* m);
  void write_observation(int i, bool fill_history);
  // A fresh command for env i (its pin or the spec's draw), the robot now heading `yaw`.
  void draw_command(int i, double yaw);

  EnvSpec spec_;
  int num_envs_;
  int privileged_dim_;
  Terrain terrain_;
  Scene scene_;
  ModelBaseline baseline_;
  ThreadPool pool_;
  int obs_dim_;
  int resample_steps_;  // control steps between command draws
  std::vector<ModelPtr> worker_models_;
  std::vector<Env> envs_;
  int history_head_ = 0;  // ring slot of the newest observation, shared by all envs

  std::vector<float> obs_, history_, privileged_, reward_, reward_terms_, torques_;
  std::vector<uint8_t> done_, timeout_;
  std::vector<float> episode_return_, episode_velocity_, step_velocity_;
  std::vector<int> episode_length_;
  std::vector<FailureState> episode_failures_;
};

}  // namespace ftquad
