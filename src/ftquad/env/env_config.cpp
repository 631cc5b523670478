#include "ftquad/env/env_config.h"

#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

ObsSpec ObsSpec::from_config(const Config& cfg) {
  ObsSpec s;
  cfg.read("obs", {{"scales.q", s.scale_q},
                   {"scales.qdot", s.scale_qdot},
                   {"scales.gravity", s.scale_gravity},
                   {"scales.action", s.scale_action},
                   {"noise.q", s.noise_q},
                   {"noise.qdot", s.noise_qdot},
                   {"noise.gravity", s.noise_gravity}});
  cfg.read("obs", {{"angular_velocity", s.angular_velocity}});
  if (s.angular_velocity)  // read only where on: policies from before the option lack the keys
    cfg.read("obs", {{"scales.angular_velocity", s.scale_angular_velocity},
                     {"noise.angular_velocity", s.noise_angular_velocity}});
  if (s.noise_q < 0 || s.noise_qdot < 0 || s.noise_gravity < 0 || s.noise_angular_velocity < 0)
    throw InputError("config keys 'obs.noise.*' must not be negative");
  return s;
}

int TaskSpec::max_episode_steps() const { return static_cast<int>(std::lround(episode_length_s / control_dt())); }

TaskSpec TaskSpec::from_config(const Config& cfg) {
  TaskSpec s;
  cfg.read("env", {{"physics_dt", s.physics_dt},
                   {"nativeccd", s.nativeccd},
                   {"decimation", s.decimation},
                   {"episode_length_s", s.episode_length_s},
                   {"history", s.history},
                   {"action_clip", s.action_clip},
                   {"termination.max_tilt_deg", s.max_tilt_deg},
                   {"termination.min_height", s.min_height},
                   {"termination.power_limit_w", s.power_limit_w},
                   {"termination.power_guard_s", s.power_guard_s},
                   {"init.joint_noise", s.init_joint_noise},
                   {"init.xy_jitter", s.init_xy_jitter},
                   {"init.yaw", s.init_yaw},
                   {"init.settle_s", s.init_settle_s}});
  s.commands = CommandSpec::from_config(cfg);
  if (!(s.physics_dt > 0)) throw InputError("config key 'env.physics_dt' must be positive");
  if (s.decimation < 1) throw InputError("config key 'env.decimation' must be at least 1");
  if (s.history < 1) throw InputError("config key 'env.history' must be at least 1");
  if (s.init_settle_s < 0) throw InputError("config key 'env.init.settle_s' must not be negative");
  if (s.power_limit_w < 0) throw InputError("config key 'env.termination.power_limit_w' must not be negative");
  if (s.power_guard_s < 0) throw InputError("config key 'env.termination.power_guard_s' must not be negative");
  if (s.max_episode_steps() < 1)
    throw InputError("config key 'env.episode_length_s' must cover at least one control step");
  return s;
}

int TaskSpec::power_guard_steps() const { return static_cast<int>(std::floor(power_guard_s / physics_dt + 1e-9)); }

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
