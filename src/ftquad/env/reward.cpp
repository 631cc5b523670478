#include "ftquad/env/reward.h"

#include "ftquad/env/reward_total.h"

#include <algorithm>
#include <cmath>

namespace ftquad {

const std::array<std::string, kNumRewardTerms>& reward_term_names() {
  static const std::array<std::string, kNumRewardTerms> names = {
      "forward_velocity", "lateral_velocity", "yaw_rate", "vertical_velocity", "angular_velocity_xy",
      "joint_acceleration", "power", "torque", "action_rate", "collision", "feet_air_time", "alive"};
  return names;
}

RewardSpec RewardSpec::from_config(const Config& cfg) {
  RewardSpec s;
  for (int k = 0; k < kNumRewardTerms; ++k) s.scales[k] = cfg.num("reward.scales." + reward_term_names()[k]);
  s.target_velocity = cfg.num("reward.target_velocity");
  s.air_time_target = cfg.num("reward.air_time_target");
  s.clip_negative = cfg.boolean("reward.clip_negative");
  return s;
}

namespace {

double term_value(RewardTerm term, const RewardSpec& spec, const RewardInputs& in, double dt) {
  switch (term) {
    case kForwardVelocity: return std::min(in.lin_vel[0], spec.target_velocity);
    case kLateralVelocity: return in.lin_vel[1] * in.lin_vel[1];
    case kYawRate: return in.ang_vel[2] * in.ang_vel[2];
    case kVerticalVelocity: return in.lin_vel[2] * in.lin_vel[2];
    case kAngularVelocityXY: return in.ang_vel[0] * in.ang_vel[0] + in.ang_vel[1] * in.ang_vel[1];
    case kJointAcceleration: {
      double sum = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        const double a = (in.qdot[j] - in.qdot_prev[j]) / dt;
        sum += a * a;
      }
      return sum;
    }
    case kPower: return in.power;
    case kTorque: return in.torque_sq;
    case kActionRate: {
      double sum = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        const double d = in.action[j] - in.prev_action[j];
        sum += d * d;
      }
      return sum;
    }
    case kCollision: return in.collisions;
    case kFeetAirTime: return in.air_time_reward;
    case kAlive: return 1;
    case kNumRewardTerms: break;
  }
  return 0;
}

}  // namespace

float reward_total(const RewardSpec& spec, const float* terms, double penalty_weight) {
  double total = 0;
  for (int k = 0; k < kNumRewardTerms; ++k) total += (spec.scales[k] < 0 ? penalty_weight : 1.0) * terms[k];
  return static_cast<float>(spec.clip_negative ? std::max(total, 0.0) : total);
}

float compute_reward(const RewardSpec& spec, const RewardInputs& in, double dt, float* terms) {
  for (int k = 0; k < kNumRewardTerms; ++k)
    terms[k] = static_cast<float>(spec.scales[k] == 0 ? 0 : spec.scales[k] * term_value(static_cast<RewardTerm>(k), spec, in, dt) * dt);
  return reward_total(spec, terms, 1.0);
}

}  // namespace ftquad
