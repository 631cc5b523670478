#pragma once
// Everything the locomotion task reads from config, gathered once.
#include <array>

#include "ftquad/common/config.h"
#include "ftquad/env/command.h"
#include "ftquad/env/failure.h"
#include "ftquad/env/randomization.h"
#include "ftquad/env/reward.h"
#include "ftquad/robot/robot.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad {

// o_t = [q - q_default (12), qdot (12), gravity in the body frame (x, y) (2),
//        foot contacts (4), previous action (12)], each group times its scale, then with
//        task.commands on the command (vx, vy, yaw rate) (3): 42 or 45.
constexpr int kObsDim = 2 * kNumJoints + 2 + kNumFeet + kNumJoints;  // 42, without a command
inline int obs_dim(const CommandSpec& c) { return kObsDim + c.dim(); }
// Privileged = [d (16), s: base linear and angular velocity, body frame (6), m: height map,
//               f: failure flag (1), the command where on (3)]; 163 with the default
//               140-point height map and no command.
constexpr int kStateDim = 6;
inline int privileged_dim(int height_points, const CommandSpec& c) {
  return DomainParams::kDim + kStateDim + height_points + 1 + c.dim();
}

// obs.* (a deployed policy's: its scales, no noise).
struct ObsSpec {
  double scale_q{}, scale_qdot{}, scale_gravity{}, scale_action{};
  double noise_q{}, noise_qdot{}, noise_gravity{};  // half-range of uniform noise, physical units
  static ObsSpec from_config(const Config& cfg);
};

struct TaskSpec {
  double physics_dt{};
  int decimation{};
  double episode_length_s{};
  int history{};  // H
  double action_clip{};
  double max_tilt_deg{}, min_height{};  // terminations; height above the terrain
  double init_joint_noise{}, init_xy_jitter{}, init_yaw{};
  CommandSpec commands;  // task.commands

  double control_dt() const { return physics_dt * decimation; }
  int max_episode_steps() const;
  static TaskSpec from_config(const Config& cfg);
};

struct EnvSpec {
  RobotSpec robot;
  TerrainSpec terrain;
  TaskSpec task;
  ObsSpec obs;
  RewardSpec reward;
  RandomizationSpec randomization;
  FailureSpec failure;

  static EnvSpec from_config(const Config& cfg);
};

}  // namespace ftquad
