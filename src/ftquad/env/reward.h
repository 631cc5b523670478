#pragma once
// Reward terms (paper, section II-B: move forward at 0.5 m/s; penalise other motion, joint
// acceleration, power and body collisions). Each term is named, scaled in config under
// reward.scales (zero removes it) and reported on its own. As in legged_gym, a term's
// contribution is scale * value * control dt, and the total may be clipped at zero.
// Every term is zero for a robot that stands still, except `alive`, the one explicit
// bonus for staying up, and `command_tracking` under a zero command (docs/learning.md).
#include <array>
#include <string>

#include "ftquad/common/config.h"
#include "ftquad/env/command.h"
#include "ftquad/robot/robot.h"

namespace ftquad {

// The terms are one table in reward.cpp (name, value); adding one is an entry there and
// its default scale in configs/defaults.yaml (docs/extending.md). The count sizes every
// per-term array; a static_assert keeps it equal to the table's length.
inline constexpr int kNumRewardTerms = 15;
const std::array<std::string, kNumRewardTerms>& reward_term_names();  // in the table's order
int reward_term(const std::string& name);  // a term's index; std::logic_error for no such term

struct RewardSpec {
  std::array<double, kNumRewardTerms> scales{};
  double target_velocity{};   // m/s forward
  double overspeed_slope{};   // forward term's fall per m/s above the target (0: RMA's min)
  double air_time_target{};   // s
  double soft_joint_limit{};  // the share of each joint's range, about its middle, that joint_limits leaves free
  // command_tracking's error scales: an error of max(|command|, floor) pays nothing
  double floor_linear{}, floor_yaw_rate{};  // m/s, rad/s
  bool clip_negative{};

  static RewardSpec from_config(const Config& cfg);
};

// What one control step measured, for the reward.
struct RewardInputs {
  std::array<double, 3> lin_vel{}, ang_vel{};  // base, body frame
  std::array<double, kNumJoints> qdot{}, qdot_prev{};
  const float* action = nullptr;
  const float* prev_action = nullptr;
  double power = 0, torque_sq = 0;
  int collisions = 0;
  double air_time_reward = 0;
  double joint_limit_excess = 0;  // rad outside the soft joint ranges, summed over joints
  double pose_deviation = 0;      // sum over joints of |q - the default pose|, rad; 0 with task.commands off
  Command command{};              // what the robot is asked (zero with task.commands off)
};

// sum over joints of how far q lies outside the middle `soft` share of [lo, hi], rad.
double joint_limit_excess(const double* q, const double* lo, const double* hi, double soft);

// Writes each term's weighted contribution to `terms` and returns the total.
float compute_reward(const RewardSpec& spec, const RewardInputs& in, double dt, float* terms);

// The total of one step's reward from its terms (each scale x value x dt, as compute_reward
// writes them), with the penalties (the terms of negative scale) weighted by
// `penalty_weight` and clipped at zero when the spec says so. compute_reward is this with
// weight 1; the trainer's penalty curriculum (rl/runner/penalty_curriculum.h) uses less early on.
float reward_total(const RewardSpec& spec, const float* terms, double penalty_weight);

}  // namespace ftquad
