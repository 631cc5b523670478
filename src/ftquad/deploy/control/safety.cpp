#include "ftquad/deploy/control/safety.h"

#include <algorithm>
#include <cmath>

#include "ftquad/env/observation.h"

namespace ftquad::deploy {
namespace {

bool all_finite(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

std::optional<SafetyEvent> SafetySupervisor::check(const SafetyInputs& in) {
  stale_ = in.fresh ? 0 : stale_ + 1;
  missed_ = in.missed_deadline ? missed_ + 1 : 0;
  if (tripped_) return std::nullopt;
  auto event = find(in);
  tripped_ = event.has_value();
  return event;
}

std::optional<SafetyEvent> SafetySupervisor::check_command(bool live, const std::string& source) {
  if (live == command_live_) return std::nullopt;
  command_live_ = live;
  if (live) return SafetyEvent{"command_resumed", source + " gives commands again"};
  return SafetyEvent{"stale_command", source + " gives no command: a zero command (stand still) until it does"};
}

std::optional<SafetyEvent> SafetySupervisor::find(const SafetyInputs& in) const {
  if (in.robot_fault) return *in.robot_fault;
  if (stale_ > limits_.max_stale_ticks)
    return SafetyEvent{"stale_state", std::to_string(stale_) + " ticks without a fresh state packet"};
  if (missed_ >= limits_.max_missed_deadlines)
    return SafetyEvent{"missed_deadlines", std::to_string(missed_) + " deadlines missed in a row"};
  if (!in.state) return SafetyEvent{"stale_state", "no state from the robot"};
  if (in.obs && !all_finite(in.obs, info_.obs_dim()))
    return SafetyEvent{"nan_observation", "non-finite value in the observation"};
  if (in.action && !all_finite(in.action, kNumJoints))
    return SafetyEvent{"nan_action", "non-finite value in the policy's action"};
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = in.state->q[j];
    if (!(q >= info_.joint_lower[j] - limits_.joint_margin && q <= info_.joint_upper[j] + limits_.joint_margin))
      return SafetyEvent{"joint_limit", info_.joints[j] + " at " + std::to_string(q) + " rad, range [" +
                                            std::to_string(info_.joint_lower[j]) + ", " +
                                            std::to_string(info_.joint_upper[j]) + "]"};
  }
  const double cos_tilt = -body_gravity(in.state->quat.data())[2];
  if (!(cos_tilt >= std::cos(limits_.max_tilt_deg * M_PI / 180)))
    return SafetyEvent{"tilt", "base tilted " +
                                   std::to_string(std::acos(std::clamp(cos_tilt, -1.0, 1.0)) * 180 / M_PI) +
                                   " deg (limit " + std::to_string(limits_.max_tilt_deg) + ")"};
  return std::nullopt;
}

}  // namespace ftquad::deploy
