#pragma once
// Steering a command policy by hand: one key press steps the command, sticks scale into the
// trained ranges. `ftquad play` (window keys, a gamepad) and `ftquad deploy` (the terminal's
// keys, a gamepad, the A1's remote) steer through these, so a key or a stick asks the same
// of the policy everywhere.
#include "ftquad/env/command.h"

namespace ftquad {

// What a key asks: W/Up faster, S/Down slower, A/Left and D/Right sideways, Q/E turn left
// and right, Space stop.
enum class Steer { kFaster, kSlower, kLeft, kRight, kTurnLeft, kTurnRight, kStop };

// One key press's step, and a stick's dead zone.
constexpr double kVxStep = 0.25, kVyStep = 0.1, kYawStep = 0.5, kStickDeadZone = 0.1;

// `c` clamped into the ranges of `spec` (vx, vy, yaw_rate).
Command clamp_command(const CommandSpec& spec, const Command& c);
// `c` after one key press, clamped.
Command steer(const CommandSpec& spec, const Command& c, Steer s);
// Sticks in [-1, 1] (forward, left, turn left: positive), each 0 inside the dead zone, then
// scaled so that 1 asks the range's maximum and -1 its minimum.
Command stick_command(const CommandSpec& spec, double forward, double left, double turn_left);

}  // namespace ftquad
