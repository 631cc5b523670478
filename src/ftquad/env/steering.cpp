#include "ftquad/env/steering.h"

#include <algorithm>
#include <cmath>

namespace ftquad {

Command clamp_command(const CommandSpec& spec, const Command& c) {
  return {std::clamp(c[0], spec.vx.first, spec.vx.second), std::clamp(c[1], spec.vy.first, spec.vy.second),
          std::clamp(c[2], spec.yaw_rate.first, spec.yaw_rate.second)};
}

Command steer(const CommandSpec& spec, const Command& c, Steer s) {
  Command next = c;
  switch (s) {
    case Steer::kFaster:
      next[0] += kVxStep;
      break;
    case Steer::kSlower:
      next[0] -= kVxStep;
      break;
    case Steer::kLeft:
      next[1] += kVyStep;
      break;
    case Steer::kRight:
      next[1] -= kVyStep;
      break;
    case Steer::kTurnLeft:
      next[2] += kYawStep;
      break;
    case Steer::kTurnRight:
      next[2] -= kYawStep;
      break;
    case Steer::kStop:
      next = {0, 0, 0};
      break;
  }
  return clamp_command(spec, next);
}

Command stick_command(const CommandSpec& spec, double forward, double left, double turn_left) {
  auto scaled = [](double u, const std::pair<double, double>& r) {
    if (!std::isfinite(u) || std::abs(u) < kStickDeadZone) return 0.0;
    u = std::clamp(u, -1.0, 1.0);
    return u >= 0 ? u * r.second : -u * r.first;
  };
  return clamp_command(spec, {scaled(forward, spec.vx), scaled(left, spec.vy), scaled(turn_left, spec.yaw_rate)});
}

}  // namespace ftquad
