#include "ftquad/env/env_config.h"

#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

ObsSpec ObsSpec::from_config(const Config& cfg) {
  ObsSpec s;
  s.scale_q = cfg.num("obs.scales.q");
  s.scale_qdot = cfg.num("obs.scales.qdot");
  s.scale_gravity = cfg.num("obs.scales.gravity");
  s.scale_action = cfg.num("obs.scales.action");
  s.noise_q = cfg.num("obs.noise.q");
  s.noise_qdot = cfg.num("obs.noise.qdot");
  s.noise_gravity = cfg.num("obs.noise.gravity");
  if (s.noise_q < 0 || s.noise_qdot < 0 || s.noise_gravity < 0) throw InputError("config keys 'obs.noise.*' must not be negative");
  return s;
}

int TaskSpec::max_episode_steps() const { return static_cast<int>(std::lround(episode_length_s / control_dt())); }

TaskSpec TaskSpec::from_config(const Config& cfg) {
  TaskSpec s;
  s.physics_dt = cfg.num("env.physics_dt");
  s.decimation = cfg.integer("env.decimation");
  s.episode_length_s = cfg.num("env.episode_length_s");
  s.history = cfg.integer("env.history");
  s.action_clip = cfg.num("env.action_clip");
  s.max_tilt_deg = cfg.num("env.termination.max_tilt_deg");
  s.min_height = cfg.num("env.termination.min_height");
  s.init_joint_noise = cfg.num("env.init.joint_noise");
  s.init_xy_jitter = cfg.num("env.init.xy_jitter");
  s.init_yaw = cfg.num("env.init.yaw");
  s.commands = CommandSpec::from_config(cfg);
  if (!(s.physics_dt > 0)) throw InputError("config key 'env.physics_dt' must be positive");
  if (s.decimation < 1) throw InputError("config key 'env.decimation' must be at least 1");
  if (s.history < 1) throw InputError("config key 'env.history' must be at least 1");
  if (s.max_episode_steps() < 1) throw InputError("config key 'env.episode_length_s' must cover at least one control step");
  return s;
}

EnvSpec EnvSpec::from_config(const Config& cfg) {
  EnvSpec s;
  s.robot = RobotSpec::from_config(cfg);
  s.terrain = TerrainSpec::from_config(cfg);
  s.task = TaskSpec::from_config(cfg);
  s.obs = ObsSpec::from_config(cfg);
  s.reward = RewardSpec::from_config(cfg);
  s.randomization = RandomizationSpec::from_config(cfg);
  s.failure = FailureSpec::from_config(cfg, s.robot);
  return s;
}

}  // namespace ftquad
