#pragma once
// What a controller needs to run an exported policy on a robot, stored in the exported
// module itself (see export/policy_export.h) so that policy.ts is the only file to carry.
#include <array>
#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/env/env_config.h"

namespace ftquad::deploy {

struct DeployInfo {
  std::vector<std::string> joints;  // kNumJoints names, in the order of q, actions and commands
  std::array<double, kNumJoints> default_pose{}, kp{}, kd{}, torque_limits{};
  std::array<double, kNumJoints> joint_lower{}, joint_upper{};  // the model's joint ranges, rad
  double action_scale = 0, action_clip = 0;                     // q_target = default_pose + action_scale * clip(action)
  double control_dt = 0;                                        // s per policy step
  int history = 0;                                              // H, observations per forward
  double max_tilt_deg = 0;                                      // the training termination tilt
  ObsSpec obs;                                                  // scales, the angular velocity's use (no noise)
  CommandSpec commands;  // enabled: o_t holds a command (task.commands), in these trained ranges
  std::string trained_mujoco = kMujocoUnrecorded;  // the physics it trained under (an export from before: 2.2.2)

  int obs_dim() const { return ftquad::obs_dim(commands, obs); }
};

// The deployment facts of a policy trained with `config` (robot, observation, timing).
DeployInfo deploy_info(const Config& config);

}  // namespace ftquad::deploy
