#pragma once
// InputError: bad input from the user (file, config key, value, dimension). The CLI turns it
// into one message on stderr and exit code 2; library code throws it and never exits.
#include <stdexcept>
#include <string>

namespace ftquad {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

constexpr int kExitInputError = 2;
// A rank of a data-parallel job that ends because another rank died, hung or failed.
constexpr int kExitPeerLost = 3;
// `ftquad deploy`: the safety supervisor (or the robot's power protection) stopped the run in damping.
constexpr int kExitSafetyStop = 4;

}  // namespace ftquad
