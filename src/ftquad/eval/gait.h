#pragma once
// The paper's Fig. 3: the four feet's contact timeline around a joint failure.
#include <array>
#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/env/failure.h"
#include "ftquad/eval/agent.h"

namespace ftquad::eval {

struct GaitTrace {
  double dt = 0.02;
  std::vector<std::string> feet;              // row labels, in drawing order (FL, FR, RL, RR)
  std::vector<std::array<bool, 4>> contacts;  // per control step, in the order of `feet`
  double failure_time = 0, fall_time = -1;    // s; -1: did not fall
  std::string failure;                        // e.g. "FR_thigh locked (tol 0.05 rad)"
};

// One robot on `terrain` (spawned at its easiest level) for `seconds` with `failure`.
GaitTrace record_gait(const EvaluatedAgent& agent, Config env_cfg, const FailureEvent& failure, double seconds,
                      unsigned long seed, const std::string& terrain);
std::string gait_svg(const GaitTrace& trace, const std::string& title);

}  // namespace ftquad::eval
