#pragma once
// Where each part of the privileged input x_t sits, for learners that read it by name.
#include <string>
#include <vector>

namespace ftquad {

struct Slice {
  std::string name;
  int offset, size;
};
std::vector<Slice> privileged_layout(int height_points);

}  // namespace ftquad
