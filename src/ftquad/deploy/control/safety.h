#pragma once
// The controller's safety supervisor: on a non-finite observation or action, a joint beyond
// its range, excessive tilt, stale state (more than `max_stale_ticks` ticks in a row without
// a fresh packet) or a run of missed deadlines it trips, says why, and stays tripped: from
// then on the controller only sends damping. A command policy's command source that goes
// stale (and comes back) it reports without tripping: the controller asks for a zero
// command, standing still, meanwhile.
#include <optional>
#include <string>

#include "ftquad/deploy/control/deploy_info.h"
#include "ftquad/deploy/robots/robot_interface.h"

namespace ftquad::deploy {

struct SafetyLimits {
  double max_tilt_deg = 60;   // the policy's training termination by default
  double joint_margin = 0.1;  // rad beyond the joint range (MuJoCo's and real limits give a little)
  int max_stale_ticks = 3;
  int max_missed_deadlines = 5;  // in a row
};

// One tick's inputs; `obs` and `action` may be null (no action in the start-up phase).
struct SafetyInputs {
  bool fresh = false;                        // a new state packet arrived this tick
  const RobotState* state = nullptr;         // the newest state (null before any)
  const float* obs = nullptr;                // the policy's obs_dim()
  const float* action = nullptr;             // kNumJoints
  bool missed_deadline = false;              // the previous tick finished late
  const SafetyEvent* robot_fault = nullptr;  // what the robot's link tripped on, if anything
};

class SafetySupervisor {
 public:
  SafetySupervisor(const SafetyLimits& limits, const DeployInfo& info) : limits_(limits), info_(info) {}
  // Returns the event when this tick trips the supervisor.
  std::optional<SafetyEvent> check(const SafetyInputs& in);
  bool tripped() const { return tripped_; }
  // The command source's state this tick: an event ("stale_command" or "command_resumed")
  // when it changed; the first call with a stale source reports it too.
  std::optional<SafetyEvent> check_command(bool live, const std::string& source);

 private:
  std::optional<SafetyEvent> find(const SafetyInputs& in) const;
  SafetyLimits limits_;
  DeployInfo info_;
  int stale_ = 0, missed_ = 0;
  bool tripped_ = false;
  bool command_live_ = true;
};

}  // namespace ftquad::deploy
