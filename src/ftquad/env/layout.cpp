#include "ftquad/env/layout.h"

#include "ftquad/env/reward.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad {

std::vector<Slice> privileged_layout(int height_points) {
  const int s0 = DomainParams::kDim, m0 = s0 + kStateDim;
  return {{"payload_mass", 0, 1},
          {"payload_com_xy", 1, 2},
          {"motor_strength", 3, kNumJoints},
          {"friction", s0 - 1, 1},
          {"base_linear_velocity", s0, 3},
          {"base_angular_velocity", s0 + 3, 3},
          {"height_map", m0, height_points},
          {"failure_flag", m0 + height_points, 1}};
}

nlohmann::json describe_env(const EnvSpec& spec) {
  const int points = spec.terrain.num_points();
  nlohmann::json j;
  j["obs_dim"] = kObsDim;
  j["history"] = spec.task.history;
  j["privileged_dim"] = privileged_dim(points);
  j["action_dim"] = kNumJoints;
  j["joints"] = spec.robot.joints;
  j["feet"] = spec.robot.feet;
  j["terrain_types"] = tile_type_names();
  j["control_dt"] = spec.task.control_dt();
  j["reward_terms"] = reward_term_names();
  for (const Slice& s : privileged_layout(points)) j["privileged_layout"][s.name] = {s.offset, s.size};
  return j;
}

}  // namespace ftquad
