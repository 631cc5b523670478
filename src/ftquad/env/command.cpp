#include "ftquad/env/command.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

CommandSpec CommandSpec::from_config(const Config& cfg) {
  CommandSpec s;
  cfg.read("task.commands", {{"enabled", s.enabled},
                             {"vx", s.vx},
                             {"vy", s.vy},
                             {"yaw_rate", s.yaw_rate},
                             {"resample_s", s.resample_s},
                             {"heading", s.heading},
                             {"heading_range", s.heading_range},
                             {"heading_gain", s.heading_gain},
                             {"zero_share", s.zero_share}});
  if (!(s.resample_s > 0)) throw InputError("config key 'task.commands.resample_s' must be positive");
  if (s.heading_gain < 0) throw InputError("config key 'task.commands.heading_gain' must not be negative");
  if (!(s.zero_share >= 0 && s.zero_share <= 1))
    throw InputError("config key 'task.commands.zero_share' must lie in [0, 1]");
  return s;
}

double wrap_angle(double a) { return std::remainder(a, 2 * M_PI); }

double heading_yaw_rate(const CommandSpec& spec, double heading, double yaw) {
  return std::clamp(spec.heading_gain * wrap_angle(heading - yaw), spec.yaw_rate.first, spec.yaw_rate.second);
}

CommandState sample_command(const CommandSpec& spec, double yaw, Rng& rng) {
  auto draw = [&rng](const std::pair<double, double>& r) { return rng.uniform(r.first, r.second); };
  const bool zero = rng.uniform() < spec.zero_share;
  CommandState c;
  c.command = {draw(spec.vx), draw(spec.vy), draw(spec.yaw_rate)};
  c.heading = yaw + draw(spec.heading_range);
  c.hold_heading = spec.heading;
  if (zero) {
    c.command = {0, 0, 0};
    c.hold_heading = false;  // standing still: no turn toward a heading either
  }
  return c;
}

}  // namespace ftquad
