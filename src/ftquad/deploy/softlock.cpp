#include "ftquad/deploy/softlock.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad::deploy {

SoftLock::SoftLock(const std::vector<FailureEvent>& locks) {
  if (locks.size() > static_cast<size_t>(FailureState::kMax)) throw InputError("at most 12 softlocks");
  for (const auto& e : locks) state_.events[state_.count++] = e;
}

void SoftLock::apply(double t, const double* q, double* q_target) {
  state_.update(t, q);  // fires events whose time has come, recording theta_bar
  for (int k = 0; k < state_.count; ++k) {
    if (!state_.active[k]) continue;
    const int j = state_.events[k].joint;
    const double half = std::abs(state_.events[k].tolerance);
    q_target[j] = std::clamp(q_target[j], state_.center[k] - half, state_.center[k] + half);
  }
}

}  // namespace ftquad::deploy
