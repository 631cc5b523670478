#include "ftquad/viewer/gamepad.h"

#include <GLFW/glfw3.h>

#include <string>

#include "ftquad/common/error.h"

namespace ftquad::viewer {

// GLFW stays initialised after the pad (a window may share it); the process's exit ends it.
Gamepad::Gamepad(int index) : index_(index) {
  const std::string name = "--gamepad " + std::to_string(index);
  if (!glfwInit()) throw InputError(name + ": GLFW cannot start without a display (run under `xvfb-run -a`)");
  if (index < GLFW_JOYSTICK_1 || index > GLFW_JOYSTICK_LAST || !glfwJoystickIsGamepad(index))
    throw InputError(name + ": no gamepad there (GLFW lists none at that index)");
}

std::optional<Sticks> Gamepad::read() const {
  glfwPollEvents();  // where GLFW notices a pad plugged in or out
  GLFWgamepadstate pad;
  if (!glfwGetGamepadState(index_, &pad)) return std::nullopt;
  // GLFW's axes are positive right and down.
  return Sticks{-pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y], -pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X],
                -pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_X]};
}

}  // namespace ftquad::viewer
