#pragma once
// The Unitree SDK's power protection (PowerProtect): motor power, the sum over the leg motors
// of |tau x qdot|, is sampled; a counter rises with each sample over the limit and falls with
// each under it, and past `allowed` the guard trips. deploy applies it to each state the robot
// sends; the env (env.termination.power_limit_w) to each physics step, where a trip ends the
// episode as a fall, so a policy meets in training the rule that would stop it on the robot.
#include <algorithm>

namespace ftquad {

class PowerGuard {
 public:
  PowerGuard(double limit_w, int allowed) : limit_w_(limit_w), allowed_(allowed) {}
  // One sample; true while the counter is past `allowed`.
  bool over(double power_w) {
    counter_ = power_w > limit_w_ ? counter_ + 1 : std::max(0, counter_ - 1);
    return counter_ > allowed_;
  }
  int counter() const { return counter_; }
  double limit_w() const { return limit_w_; }

 private:
  double limit_w_;
  int allowed_;
  int counter_ = 0;
};

}  // namespace ftquad
