#include "ftquad/env/layout.h"

#include "ftquad/env/reward.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad {

std::vector<Slice> privileged_layout(int height_points, const CommandSpec& commands) {
  const int s0 = DomainParams::kDim, m0 = s0 + kStateDim;
  std::vector<Slice> out = {{"payload_mass", 0, 1},
                            {"payload_com_xy", 1, 2},
                            {"motor_strength", 3, kNumJoints},
                            {"friction", s0 - 1, 1},
                            {"base_linear_velocity", s0, 3},
                            {"base_angular_velocity", s0 + 3, 3},
                            {"height_map", m0, height_points},
                            {"failure_flag", m0 + height_points, 1}};
  if (commands.enabled) out.push_back({"command", m0 + height_points + 1, kCommandDim});
  return out;
}

std::vector<Slice> obs_layout(const CommandSpec& commands, const ObsSpec& obs) {
  std::vector<Slice> out = {{"q_minus_default", 0, kNumJoints},
                            {"qdot", kNumJoints, kNumJoints},
                            {"gravity_xy", 2 * kNumJoints, 2},
                            {"foot_contacts", 2 * kNumJoints + 2, kNumFeet},
                            {"previous_action", 2 * kNumJoints + 2 + kNumFeet, kNumJoints}};
  if (commands.enabled) out.push_back({"command", kObsDim, kCommandDim});
  if (obs.angular_velocity) out.push_back({"angular_velocity", kObsDim + commands.dim(), obs.angular_velocity_dim()});
  return out;
}

nlohmann::json describe_env(const EnvSpec& spec) {
  const int points = spec.terrain.num_points();
  nlohmann::json j;
  const CommandSpec& commands = spec.task.commands;
  j["obs_dim"] = obs_dim(commands, spec.obs);
  j["history"] = spec.task.history;
  j["privileged_dim"] = privileged_dim(points, commands);
  j["action_dim"] = kNumJoints;
  j["joints"] = spec.robot.joints;
  j["feet"] = spec.robot.feet;
  j["terrain_types"] = tile_type_names();
  j["control_dt"] = spec.task.control_dt();
  j["reward_terms"] = reward_term_names();
  j["commands"] = commands.enabled;
  for (const Slice& s : obs_layout(commands, spec.obs)) j["obs_layout"][s.name] = {s.offset, s.size};
  for (const Slice& s : privileged_layout(points, commands)) j["privileged_layout"][s.name] = {s.offset, s.size};
  return j;
}

}  // namespace ftquad
