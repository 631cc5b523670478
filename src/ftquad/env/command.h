#pragma once
// Velocity commands (task.commands): what the robot is asked to do, (vx, vy) in the body
// frame and the yaw rate, drawn per env from configured ranges and resampled at an
// interval. Off (the paper's task) the policy sees no command and walks forward.
#include <array>
#include <utility>

#include "ftquad/common/config.h"
#include "ftquad/common/rng.h"

namespace ftquad {

inline constexpr int kCommandDim = 3;  // vx (m/s), vy (m/s), yaw rate (rad/s)
using Command = std::array<double, kCommandDim>;

struct CommandSpec {
  bool enabled{};
  std::pair<double, double> vx{}, vy{}, yaw_rate{};
  double resample_s{};                        // s between draws
  bool heading{};                             // true: the yaw rate follows a heading drawn from `heading_range`
  std::pair<double, double> heading_range{};  // rad, relative to the heading at the draw
  double heading_gain{};                      // yaw rate per rad of heading error
  double zero_share{};                        // share of draws that ask the robot to stand still

  int dim() const { return enabled ? kCommandDim : 0; }  // floats the command adds to o_t and x_t
  static CommandSpec from_config(const Config& cfg);
};

// One env's command and, in heading mode, the heading it holds.
struct CommandState {
  Command command{};
  double heading = 0;  // rad, world frame
  bool hold_heading = false;
};

// A fresh draw for a robot now at `yaw` (one uniform per value, the zero share first).
CommandState sample_command(const CommandSpec& spec, double yaw, Rng& rng);
// The yaw rate that turns a robot at `yaw` toward `heading`: gain x the wrapped error,
// clamped to the spec's yaw-rate range.
double heading_yaw_rate(const CommandSpec& spec, double heading, double yaw);
// Heading error wrapped to (-pi, pi].
double wrap_angle(double a);

}  // namespace ftquad
