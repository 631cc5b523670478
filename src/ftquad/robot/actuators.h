#pragma once
// How each controlled joint is driven. ftquad's PD runs in code and writes joint torques
// into ctrl; an actuator that reads ctrl as something else (a position or velocity servo,
// as MuJoCo Menagerie's Unitree models use, a general actuator with a bias, a geared motor)
// would turn that torque into another force, silently. So at load every actuator on a
// controlled joint is made a plain torque motor: gain 1, no bias, gear 1 (its force and
// control ranges rescaled by the old gear, a servo's ctrl range, in radians, dropped: the
// config's torque limits clip). An actuator with activation dynamics is refused, since it
// would filter the torque over time. The robot's own dynamics are unchanged.
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "ftquad/robot/robot.h"

namespace ftquad {

struct JointDrive {
  std::string joint;
  std::string actuator;  // empty: none, the torque goes in through qfrc_applied
  std::string found;     // the actuator as the model had it, e.g. "position servo (kp 100)"
  bool converted = false;
};

// Rewrites `m` as above; InputError naming the actuator and its type for one it refuses.
std::vector<JointDrive> make_torque_drives(mjModel* m, const RobotSpec& spec);

}  // namespace ftquad
