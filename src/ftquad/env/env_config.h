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

// obs.* (a deployed policy's: its scales, no noise).
struct ObsSpec {
  double scale_q{}, scale_qdot{}, scale_gravity{}, scale_action{};
  double noise_q{}, noise_qdot{}, noise_gravity{};  // half-range of uniform noise, physical units
  // obs.angular_velocity: o_t also holds the IMU's angular velocity (off in the paper's o_t).
  bool angular_velocity = false;
  double scale_angular_velocity{}, noise_angular_velocity{};
  int angular_velocity_dim() const { return angular_velocity ? 3 : 0; }
  static ObsSpec from_config(const Config& cfg);
};

// o_t = [q - q_default (12), qdot (12), gravity in the body frame (x, y) (2),
//        foot contacts (4), previous action (12)], each group times its scale, then with
//        task.commands on the command (vx, vy, yaw rate) (3), then with obs.angular_velocity
//        on the base's angular velocity in the body frame (3), times its scale: 42 to 48.
constexpr int kObsDim = 2 * kNumJoints + 2 + kNumFeet + kNumJoints;  // 42, the paper's
inline int obs_dim(const CommandSpec& c, const ObsSpec& o) { return kObsDim + c.dim() + o.angular_velocity_dim(); }
// Privileged = [d (16), s: base linear and angular velocity, body frame (6), m: height map,
//               f: failure flag (1), the command where on (3)]; 163 with the default
//               140-point height map and no command.
constexpr int kStateDim = 6;
inline int privileged_dim(int height_points, const CommandSpec& c) {
  return DomainParams::kDim + kStateDim + height_points + 1 + c.dim();
}

struct TaskSpec {
  double physics_dt{};
  bool nativeccd = true;  // MuJoCo 3+'s convex collider (env.nativeccd); 2.2.2 has libccd's alone
  int decimation{};
  double episode_length_s{};
  int history{};  // H
  double action_clip{};
  double max_tilt_deg{}, min_height{};  // terminations; height above the terrain
  // The robot's power guard as a termination (robot/power_guard.h); 0 W: off.
  double power_limit_w{}, power_guard_s{};
  double init_joint_noise{}, init_xy_jitter{}, init_yaw{};
  double init_settle_s{};  // the longest stand at the default pose before an episode's first step
  CommandSpec commands;    // task.commands

  double control_dt() const { return physics_dt * decimation; }
  // Physics steps over the power limit (net) that power_guard_s allows before the guard trips.
  int power_guard_steps() const;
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
