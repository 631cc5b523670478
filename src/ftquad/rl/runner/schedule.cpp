#include "ftquad/rl/runner/schedule.h"

#include <algorithm>

#include "ftquad/common/error.h"

namespace ftquad::rl {

RampKind parse_ramp_kind(const std::string& name) {
  if (name == "budget") return RampKind::kBudget;
  if (name == "iterations") return RampKind::kIterations;
  throw InputError("config key 'train.jt.ramp' must be budget or iterations, got '" + name + "'");
}

ScheduleSpec ScheduleSpec::from_config(const Config& cfg) {
  ScheduleSpec s;
  std::string ramp;
  cfg.read("train.jt", {{"criterion.episode_length_s", s.episode_length_s},
                        {"criterion.forward_velocity", s.forward_velocity},
                        {"criterion.return_share", s.return_share},
                        {"criterion.hold", s.hold},
                        {"ramp", ramp},
                        {"ramp_end_fraction", s.ramp_end_fraction},
                        {"ramp_iterations", s.ramp_iterations}});
  s.walk_return =
      cfg.num("reward.scales.forward_velocity") * cfg.num("reward.target_velocity") * cfg.num("env.episode_length_s");
  if (s.return_share < 0 || s.return_share > 1)
    throw InputError("'train.jt.criterion.return_share' must lie in [0, 1]");
  s.ramp = parse_ramp_kind(ramp);
  s.budget_frames = static_cast<int64_t>(cfg.num("train.frames"));
  const auto beta = cfg.nums("train.jt.beta", 2);
  s.beta_start = beta[0];
  s.beta_end = beta[1];
  if (s.hold < 1 || s.ramp_iterations < 1)
    throw InputError("'train.jt.criterion.hold' and 'train.jt.ramp_iterations' must be at least 1");
  if (!(s.ramp_end_fraction > 0 && s.ramp_end_fraction <= 1))
    throw InputError("'train.jt.ramp_end_fraction' must lie in (0, 1]");
  if (s.beta_start < 0 || s.beta_end < 0) throw InputError("'train.jt.beta' must not be negative");
  return s;
}

void JointSchedule::observe(double episode_length_s, double forward_velocity, double mean_return, int64_t frames) {
  frames_ = frames;
  if (ramp_ >= 0) {
    ++ramp_;
    return;
  }
  const bool met = episode_length_s >= spec_.episode_length_s && forward_velocity >= spec_.forward_velocity &&
                   (spec_.return_share == 0 || mean_return >= spec_.return_share * spec_.walk_return);
  held_ = met ? held_ + 1 : 0;
  if (held_ >= spec_.hold) ramp_ = 0, ramp_start_ = frames;
}

double JointSchedule::alpha() const {
  if (ramp_ < 0) return 0.0;
  if (spec_.ramp == RampKind::kIterations) return std::min(1.0, static_cast<double>(ramp_) / spec_.ramp_iterations);
  // A criterion met only after the planned end stretches the ramp to the end of the budget.
  const double planned = spec_.ramp_end_fraction * static_cast<double>(spec_.budget_frames);
  const double end = ramp_start_ < planned ? planned : static_cast<double>(spec_.budget_frames);
  if (end <= static_cast<double>(ramp_start_)) return 1.0;
  return std::clamp(static_cast<double>(frames_ - ramp_start_) / (end - static_cast<double>(ramp_start_)), 0.0, 1.0);
}

}  // namespace ftquad::rl
