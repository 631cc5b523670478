#pragma once
// The paper's softlock (section III-D): from the failure time on, the commanded target of the
// failed joint is clamped into its failure range [theta_bar - |tol|, theta_bar + |tol|],
// theta_bar being the joint's measured angle at that time. The robot's motor stays healthy;
// only the controller pretends the joint is locked.
#include <vector>

#include "ftquad/env/failure.h"

namespace ftquad::deploy {

class SoftLock {
 public:
  explicit SoftLock(const std::vector<FailureEvent>& locks);
  // t: seconds since the run started; q: measured angles; clamps q_target in place.
  void apply(double t, const double* q, double* q_target);
  const FailureState& state() const { return state_; }

 private:
  FailureState state_;
};

}  // namespace ftquad::deploy
