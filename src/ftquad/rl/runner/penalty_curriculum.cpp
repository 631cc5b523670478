#include "ftquad/rl/runner/penalty_curriculum.h"

#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad::rl {

PenaltyCurriculumSpec PenaltyCurriculumSpec::from_config(const Config& cfg) {
  PenaltyCurriculumSpec s;
  cfg.read("train.penalty_curriculum", {{"initial", s.initial}, {"end_fraction", s.end_fraction}});
  if (!(s.initial > 0 && s.initial <= 1) || !(s.end_fraction > 0 && s.end_fraction <= 1))
    throw InputError("'train.penalty_curriculum' needs initial in (0, 1] and end_fraction in (0, 1]");
  return s;
}

double PenaltyCurriculum::weight(int64_t frames) const {
  const double end = spec_.end_fraction * static_cast<double>(budget_);
  if (!(static_cast<double>(frames) < end)) return 1.0;
  return std::pow(spec_.initial, 1.0 - static_cast<double>(frames) / end);
}

}  // namespace ftquad::rl
