#pragma once
// RMA's penalty curriculum: without a reward floor, a robot that is still learning to balance
// pays more in penalties than it earns, so its clipped reward is 0 everywhere and PPO has no
// signal. The learner therefore sees the penalties weighted by k, which grows geometrically
// from `initial` at the start to 1 at `end_fraction` of the frame budget (RMA: k_0 = 0.03,
// k <- k^0.997 per iteration; here tied to the budget so every scale gets the same shape).
// The env's reward, its logged returns and every evaluation keep the full penalties.
#include <cstdint>

#include "ftquad/common/config.h"

namespace ftquad::rl {

struct PenaltyCurriculumSpec {
  double initial{};       // k at frame 0 (1: no curriculum)
  double end_fraction{};  // k reaches 1 at this fraction of the budget
  static PenaltyCurriculumSpec from_config(const Config& cfg);
};

class PenaltyCurriculum {
 public:
  PenaltyCurriculum(const PenaltyCurriculumSpec& spec, int64_t budget_frames) : spec_(spec), budget_(budget_frames) {}
  double weight(int64_t frames) const;  // k after `frames` frames of training

 private:
  PenaltyCurriculumSpec spec_;
  int64_t budget_;
};

}  // namespace ftquad::rl
