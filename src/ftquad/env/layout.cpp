#include "ftquad/env/layout.h"

#include "ftquad/env/env_config.h"

namespace ftquad {

std::vector<Slice> privileged_layout(int height_points) {
  const int s0 = DomainParams::kDim, m0 = s0 + kStateDim;
  return {{"payload_mass", 0, 1},
          {"payload_com_xy", 1, 2},
          {"motor_strength", 3, kNumJoints},
          {"friction", s0 - 1, 1},
          {"base_linear_velocity", s0, 3},
          {"base_angular_velocity", s0 + 3, 3},
          {"height_map", m0, height_points},
          {"failure_flag", m0 + height_points, 1}};
}

}  // namespace ftquad
