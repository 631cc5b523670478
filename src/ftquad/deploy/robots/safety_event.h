#pragma once
// Why the controller switched to damping: the supervisor's reason (nan_observation,
// nan_action, joint_limit, tilt, stale_state, missed_deadlines) or the robot link's
// (power_protection), with a detail for the log; and its reports on a command source
// (stale_command, command_resumed), which switch nothing to damping.
#include <string>

namespace ftquad::deploy {

struct SafetyEvent {
  std::string reason;
  std::string detail;
};

}  // namespace ftquad::deploy
