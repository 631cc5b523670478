// `ftquad info`: the dimensions and names a learner or a deployment needs.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/env/env_config.h"
#include "ftquad/env/layout.h"
#include "ftquad/env/scene.h"
#include "ftquad/robot/actuators.h"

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
    nlohmann::json j = describe_env(spec);
    j["mujoco"] = mujoco_version();
    // How each joint is driven, as the model has it and as ftquad drives it (Scene made it so).
    char error[1024] = "";
    mjModel* bare = mj_loadXML(spec.robot.model.c_str(), nullptr, error, sizeof error);
    for (const JointDrive& d : make_torque_drives(bare, spec.robot))
      j["drives"].push_back({{"joint", d.joint},
                             {"actuator", d.actuator},
                             {"in_model", d.found},
                             {"driven_by", d.actuator.empty() ? "torque (qfrc_applied)" : "torque motor (ctrl = N m)"},
                             {"converted", d.converted}});
    mj_deleteModel(bare);
    if (*json) {
      std::cout << j.dump(2) << "\n";
    } else {
      for (auto it = j.begin(); it != j.end(); ++it) std::cout << it.key() << ": " << it.value().dump() << "\n";
    }
  });
}

}  // namespace ftquad::cli
