#pragma once
// The deployment controller: a 50 Hz loop on absolute deadlines that reads the robot's state,
// builds o_t and the history with the env's own observation code, and commands joint PD
// targets. A start-up phase first moves the joints from the measured pose to the default
// pose; then the policy takes over (its history starting afresh, as at an episode start).
// Softlocks (the paper's physical test: the failed joint's target is clamped into its failure
// range around its angle at the failure time) and the safety supervisor, which can switch to
// damping. A command policy takes its velocity command from one CommandSource, polled every
// tick; while the source is stale the command is zero and the supervisor says so.
#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "ftquad/deploy/control/command_source.h"
#include "ftquad/deploy/control/deploy_info.h"
#include "ftquad/deploy/control/safety.h"
#include "ftquad/deploy/robots/robot_interface.h"
#include "ftquad/deploy/wire/history.h"
#include "ftquad/env/failure.h"

namespace ftquad::deploy {

// history (H x obs_dim, oldest first) -> 12 raw actions.
using PolicyFn = std::function<void(const float* history, float* action)>;

struct DeployOptions {
  double seconds = 10;                  // the whole run, start-up included
  double startup_s = 2;                 // measured pose -> default pose
  std::vector<FailureEvent> softlocks;  // kSoftLock events, times from the start of the run
  SafetyLimits limits;
  bool realtime = true;                     // false: no sleeping (an in-process robot that steps with each command)
  const std::atomic<bool>* stop = nullptr;  // set (by a signal) to end the run early
  // With a robot that has the A1's remote: after the start-up, hold the default pose until
  // the operator's start chord. The stop chord ends the run in damping whatever this says.
  bool start_on_remote = false;
  // Where a command policy's command comes from (required for one, refused for any other).
  CommandSource* command = nullptr;
};

// The A1 remote's chords: L2 + A starts the policy (start_on_remote), L2 + B stops the run.
constexpr uint16_t kStartChord = a1::kL2 | a1::kA, kStopChord = a1::kL2 | a1::kB;

// A policy that takes a command needs a source of one, and one that takes none refuses a
// source (its commands would go nowhere): InputError otherwise.
void require_command_match(const DeployInfo& info, bool command_source);

enum class Phase { kStartup, kPolicy, kDamping };
const char* phase_name(Phase p);

class Controller {
 public:
  Controller(const DeployInfo& info, PolicyFn policy, RobotInterface& robot, const DeployOptions& options);

  // Runs the loop and returns the log: per-tick timing, safety events, summary.
  nlohmann::json run();

  // One tick (the loop's body, public for tests): `fresh` is the state that arrived since
  // the last tick, if any. Returns the command to send (damping from the remote's stop on).
  MotorCommand tick(const std::optional<RobotState>& fresh, bool missed_deadline);

  Phase phase() const { return phase_; }
  bool operator_stopped() const { return operator_stop_; }
  const float* observation() const { return obs_.data(); }
  const ObservationHistory& history() const { return history_; }
  const std::vector<SafetyEvent>& events() const { return events_; }
  const std::vector<SafetyEvent>& command_events() const { return command_events_; }
  const Command& command() const { return command_; }  // what o_t carries (a command policy)
  const FailureState& softlocks() const { return softlocks_; }
  double last_inference_us() const { return inference_us_; }

 private:
  void observe();
  void take_command(double t, const std::optional<RobotState>& fresh);
  void supervise_command(double t);
  MotorCommand startup_command(double t) const;
  MotorCommand policy_command(double t);

  DeployInfo info_;
  PolicyFn policy_;
  RobotInterface& robot_;
  DeployOptions options_;
  SafetySupervisor safety_;
  FailureState softlocks_;
  ObservationHistory history_;
  std::optional<RobotState> state_;
  std::array<double, kNumJoints> startup_pose_{};
  std::array<float, kNumJoints> last_action_{}, action_{};
  std::vector<float> obs_;
  std::vector<SafetyEvent> events_;
  std::vector<double> event_times_;
  std::vector<SafetyEvent> command_events_;
  std::vector<double> command_event_times_;
  Command command_{};
  bool command_live_ = false;
  Phase phase_ = Phase::kStartup;
  long ticks_ = 0;
  double inference_us_ = 0;
  // Odometry at the policy's start, for the distance walked along the heading then.
  std::array<double, 3> start_position_{};
  double start_yaw_ = 0, start_time_ = -1;
  bool have_startup_pose_ = false;
  bool operator_stop_ = false;  // the remote's stop chord came
};

}  // namespace ftquad::deploy
