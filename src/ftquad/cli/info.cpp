// `ftquad info`: the dimensions and names a learner or a deployment needs.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/env/env_config.h"
#include "ftquad/env/scene.h"

namespace ftquad::cli {

void add_info(CLI::App& app) {
  auto opts = std::make_shared<ConfigOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("info", "print observation, history, privileged and action sizes, joints, feet");
  opts->add_to(cmd, "configs/defaults.yaml");
  cmd->add_flag("--json", *json, "print JSON");
  cmd->callback([opts, json] {
    const EnvSpec spec = EnvSpec::from_config(opts->load());
    const Terrain terrain(spec.terrain);
    const Scene scene(spec.robot, terrain, spec.task.physics_dt);  // validates the model against the config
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
    const int s0 = DomainParams::kDim, m0 = s0 + kStateDim;
    j["privileged_layout"] = {{"payload_mass", {0, 1}},
                              {"payload_com_xy", {1, 2}},
                              {"motor_strength", {3, kNumJoints}},
                              {"friction", {s0 - 1, 1}},
                              {"base_linear_velocity", {s0, 3}},
                              {"base_angular_velocity", {s0 + 3, 3}},
                              {"height_map", {m0, points}},
                              {"failure_flag", {m0 + points, 1}}};  // [offset, size]
    if (*json) {
      std::cout << j.dump(2) << "\n";
    } else {
      for (auto it = j.begin(); it != j.end(); ++it) std::cout << it.key() << ": " << it.value().dump() << "\n";
    }
  });
}

}  // namespace ftquad::cli
