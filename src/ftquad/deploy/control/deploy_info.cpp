#include "ftquad/deploy/control/deploy_info.h"

#include <string>
#include <vector>

#include "ftquad/env/scene.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad::deploy {

DeployInfo deploy_info(const Config& config) {
  Config flat = config;  // the joint ranges need the robot compiled; terrain does not matter
  flat.set("terrain.types", YAML::Node(std::vector<std::string>{"flat"}));
  const EnvSpec spec = EnvSpec::from_config(flat);
  const Terrain terrain(spec.terrain);
  const Scene scene(spec.robot, terrain, spec.task.physics_dt);
  DeployInfo d;
  d.joints = spec.robot.joints;
  d.default_pose = spec.robot.default_pose;
  d.kp.fill(spec.robot.kp);
  d.kd.fill(spec.robot.kd);
  d.torque_limits = spec.robot.torque_limits;
  d.joint_lower = scene.robot().range_lo;
  d.joint_upper = scene.robot().range_hi;
  d.action_scale = spec.robot.action_scale;
  d.action_clip = spec.task.action_clip;
  d.control_dt = spec.task.control_dt();
  d.history = spec.task.history;
  d.max_tilt_deg = spec.task.max_tilt_deg;
  d.obs = spec.obs;
  if (spec.task.commands.enabled) d.commands = spec.task.commands;
  return d;
}

}  // namespace ftquad::deploy
