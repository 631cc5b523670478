#include "ftquad/env/reward.h"

#include "ftquad/common/error.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace ftquad {

namespace {

// stand_still's zero command: every component below this (m/s, rad/s)
constexpr double kStandStillBelow = 0.1;

double sum_of_squares(const double* v) {
  double sum = 0;
  for (int j = 0; j < kNumJoints; ++j) sum += v[j] * v[j];
  return sum;
}

struct Term {
  const char* name;  // reward.scales.<name>, reward_terms.<name>
  double (*value)(const RewardSpec& spec, const RewardInputs& in, double dt);
};

const Term kTerms[] = {
    // min(vx, v*) - overspeed_slope * max(vx - v*, 0), body frame: RMA's forward term, which
    // pays nothing for speed above the target, with a slope down past it (docs/learning.md)
    {"forward_velocity",
     [](const RewardSpec& s, const RewardInputs& in, double) {
       const double vx = in.lin_vel[0], v = s.target_velocity;
       return std::min(vx, v) - s.overspeed_slope * std::max(vx - v, 0.0);
     }},
    {"lateral_velocity",
     [](const RewardSpec&, const RewardInputs& in, double) { return in.lin_vel[1] * in.lin_vel[1]; }},
    {"yaw_rate", [](const RewardSpec&, const RewardInputs& in, double) { return in.ang_vel[2] * in.ang_vel[2]; }},
    {"vertical_velocity",
     [](const RewardSpec&, const RewardInputs& in, double) { return in.lin_vel[2] * in.lin_vel[2]; }},
    {"angular_velocity_xy", [](const RewardSpec&, const RewardInputs& in,
                               double) { return in.ang_vel[0] * in.ang_vel[0] + in.ang_vel[1] * in.ang_vel[1]; }},
    // sum qddot^2, the control-rate finite difference
    {"joint_acceleration",
     [](const RewardSpec&, const RewardInputs& in, double dt) {
       std::array<double, kNumJoints> a{};
       for (int j = 0; j < kNumJoints; ++j) a[j] = (in.qdot[j] - in.qdot_prev[j]) / dt;
       return sum_of_squares(a.data());
     }},
    // sum |tau * qdot| and sum tau^2, means over the physics substeps
    {"power", [](const RewardSpec&, const RewardInputs& in, double) { return in.power; }},
    {"torque", [](const RewardSpec&, const RewardInputs& in, double) { return in.torque_sq; }},
    // sum (a_t - a_{t-1})^2
    {"action_rate",
     [](const RewardSpec&, const RewardInputs& in, double) {
       std::array<double, kNumJoints> d{};
       for (int j = 0; j < kNumJoints; ++j) d[j] = in.action[j] - in.prev_action[j];
       return sum_of_squares(d.data());
     }},
    // collision-body geoms touching the ground
    {"collision", [](const RewardSpec&, const RewardInputs& in, double) { return static_cast<double>(in.collisions); }},
    // sum over feet touching down of (air time - target)
    {"feet_air_time", [](const RewardSpec&, const RewardInputs& in, double) { return in.air_time_reward; }},
    // 1 - the command's relative error, the forward term's tent in every direction: 1 when
    // tracking, at most 0 for standing when asked to move by at least the floor, less for
    // any miss, faster or slower (docs/learning.md)
    {"command_tracking",
     [](const RewardSpec& s, const RewardInputs& in, double) {
       const Command& c = in.command;
       const double linear =
           std::hypot(in.lin_vel[0] - c[0], in.lin_vel[1] - c[1]) / std::max(std::hypot(c[0], c[1]), s.floor_linear);
       const double yaw = std::abs(in.ang_vel[2] - c[2]) / std::max(std::abs(c[2]), s.floor_yaw_rate);
       return 1 - std::hypot(linear, yaw);
     }},
    // 1 while the episode runs: the one explicit bonus for staying up
    {"alive", [](const RewardSpec&, const RewardInputs&, double) { return 1.0; }},
    // rad outside the soft joint ranges: MuJoCo's limits are soft, so a gait can lean on a
    // joint's stop that the robot's hardware and deploy's safety check do not give
    // (docs/learning.md)
    {"joint_limits", [](const RewardSpec&, const RewardInputs& in, double) { return in.joint_limit_excess; }},
    // rad away from the default pose while the command is zero (legged_gym's stand_still):
    // command_tracking measures a creep against its floor, so it charges little for one
    {"stand_still",
     [](const RewardSpec&, const RewardInputs& in, double) {
       const Command& c = in.command;
       const bool zero = std::hypot(c[0], c[1]) < kStandStillBelow && std::abs(c[2]) < kStandStillBelow;
       return zero ? in.pose_deviation : 0.0;
     }},
};
static_assert(std::size(kTerms) == kNumRewardTerms, "kNumRewardTerms (reward.h) must count kTerms");

}  // namespace

const std::array<std::string, kNumRewardTerms>& reward_term_names() {
  static const std::array<std::string, kNumRewardTerms> names = [] {
    std::array<std::string, kNumRewardTerms> n;
    for (int k = 0; k < kNumRewardTerms; ++k) n[k] = kTerms[k].name;
    return n;
  }();
  return names;
}

int reward_term(const std::string& name) {
  for (int k = 0; k < kNumRewardTerms; ++k)
    if (name == kTerms[k].name) return k;
  throw std::logic_error("no reward term '" + name + "'");
}

RewardSpec RewardSpec::from_config(const Config& cfg) {
  RewardSpec s;
  for (int k = 0; k < kNumRewardTerms; ++k) s.scales[k] = cfg.num("reward.scales." + reward_term_names()[k]);
  cfg.read("reward", {{"target_velocity", s.target_velocity},
                      {"overspeed_slope", s.overspeed_slope},
                      {"air_time_target", s.air_time_target},
                      {"soft_joint_limit", s.soft_joint_limit},
                      {"command_floor.linear", s.floor_linear},
                      {"command_floor.yaw_rate", s.floor_yaw_rate},
                      {"clip_negative", s.clip_negative}});
  if (s.overspeed_slope < 0) throw InputError("'reward.overspeed_slope' must not be negative");
  if (!(s.soft_joint_limit > 0 && s.soft_joint_limit <= 1))
    throw InputError("'reward.soft_joint_limit' must be in (0, 1]");
  if (!(s.floor_linear > 0 && s.floor_yaw_rate > 0)) throw InputError("'reward.command_floor.*' must be positive");
  return s;
}

double joint_limit_excess(const double* q, const double* lo, const double* hi, double soft) {
  double excess = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const double mid = (lo[j] + hi[j]) / 2, half = soft * (hi[j] - lo[j]) / 2;
    excess += std::max(mid - half - q[j], 0.0) + std::max(q[j] - (mid + half), 0.0);
  }
  return excess;
}

float reward_total(const RewardSpec& spec, const float* terms, double penalty_weight) {
  double total = 0;
  for (int k = 0; k < kNumRewardTerms; ++k) total += (spec.scales[k] < 0 ? penalty_weight : 1.0) * terms[k];
  return static_cast<float>(spec.clip_negative ? std::max(total, 0.0) : total);
}

float compute_reward(const RewardSpec& spec, const RewardInputs& in, double dt, float* terms) {
  for (int k = 0; k < kNumRewardTerms; ++k)
    terms[k] = static_cast<float>(spec.scales[k] == 0 ? 0 : spec.scales[k] * kTerms[k].value(spec, in, dt) * dt);
  return reward_total(spec, terms, 1.0);
}

}  // namespace ftquad
