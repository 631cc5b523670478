#pragma once
// A gamepad through GLFW's gamepad API (SDL's standard mapping: left stick, right stick),
// for steering a command policy in `ftquad play` and `ftquad deploy`. GLFW's joystick API
// needs GLFW initialised, which on X11 needs a display (`xvfb-run -a` where there is none).
#include <optional>

namespace ftquad::viewer {

struct Sticks {
  double forward = 0, left = 0, turn_left = 0;  // left stick up, left stick left, right stick left; each in [-1, 1]
};

class Gamepad {
 public:
  // InputError when GLFW cannot start or INDEX is not a gamepad GLFW lists ("--gamepad INDEX: ...").
  explicit Gamepad(int index);
  // The sticks now, or none when the pad has gone away.
  std::optional<Sticks> read() const;
  int index() const { return index_; }

 private:
  int index_;
};

}  // namespace ftquad::viewer
