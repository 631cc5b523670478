#pragma once
// Where each part of the privileged input x_t sits, for learners that read it by name, and
// the env's whole layout as `ftquad info` and the Python module's spec() give it.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "ftquad/env/env_config.h"

namespace ftquad {

struct Slice {
  std::string name;
  int offset, size;
};
std::vector<Slice> privileged_layout(int height_points, const CommandSpec& commands);
// Where each group of o_t sits (env_config.h): then the command and the angular velocity
// where they are on.
std::vector<Slice> obs_layout(const CommandSpec& commands, const ObsSpec& obs);

// Dimensions, names (joints, feet, terrain types, reward terms), control dt and the
// observation and privileged layouts (name: [offset, size]).
nlohmann::json describe_env(const EnvSpec& spec);

}  // namespace ftquad
