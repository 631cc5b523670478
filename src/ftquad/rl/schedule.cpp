#include "ftquad/rl/schedule.h"

#include <algorithm>

#include "ftquad/common/error.h"

namespace ftquad::rl {

ScheduleSpec ScheduleSpec::from_config(const Config& cfg) {
  ScheduleSpec s;
  s.episode_length_s = cfg.num("train.jt.criterion.episode_length_s");
  s.forward_velocity = cfg.num("train.jt.criterion.forward_velocity");
  s.hold = cfg.integer("train.jt.criterion.hold");
  s.ramp_iterations = cfg.integer("train.jt.ramp_iterations");
  const auto beta = cfg.nums("train.jt.beta", 2);
  s.beta_start = beta[0];
  s.beta_end = beta[1];
  if (s.hold < 1 || s.ramp_iterations < 1) throw InputError("'train.jt.criterion.hold' and 'train.jt.ramp_iterations' must be at least 1");
  if (s.beta_start < 0 || s.beta_end < 0) throw InputError("'train.jt.beta' must not be negative");
  return s;
}

void JointSchedule::observe(double episode_length_s, double forward_velocity) {
  if (ramp_ >= 0) {
    ++ramp_;
    return;
  }
  const bool met = episode_length_s >= spec_.episode_length_s && forward_velocity >= spec_.forward_velocity;
  held_ = met ? held_ + 1 : 0;
  if (held_ >= spec_.hold) ramp_ = 0;
}

double JointSchedule::alpha() const {
  return ramp_ < 0 ? 0.0 : std::min(1.0, static_cast<double>(ramp_) / spec_.ramp_iterations);
}

}  // namespace ftquad::rl
