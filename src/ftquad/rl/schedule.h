#pragma once
// The joint-training schedule of alpha and beta. alpha stays 0 (the policy acts on the
// teacher's z) until the policy controls well: every criterion holds for `hold` iterations in
// a row. Then alpha ramps linearly to 1 over `ramp_iterations` while beta goes from
// beta_start to beta_end with it; from then on only z_hat drives the policy.
#include "ftquad/common/config.h"

namespace ftquad::rl {

struct ScheduleSpec {
  double episode_length_s = 8, forward_velocity = 0.3;
  int hold = 5, ramp_iterations = 40;
  double beta_start = 1, beta_end = 0.1;
  static ScheduleSpec from_config(const Config& cfg);
};

class JointSchedule {
 public:
  explicit JointSchedule(const ScheduleSpec& spec) : spec_(spec) {}
  // One call per training iteration, with that iteration's statistics.
  void observe(double episode_length_s, double forward_velocity);
  double alpha() const;
  double beta() const { return spec_.beta_start + (spec_.beta_end - spec_.beta_start) * alpha(); }

  // State, for checkpoints.
  int held() const { return held_; }
  int ramp() const { return ramp_; }
  void restore(int held, int ramp) { held_ = held, ramp_ = ramp; }

 private:
  ScheduleSpec spec_;
  int held_ = 0;   // iterations in a row that met the criterion
  int ramp_ = -1;  // iterations since the ramp began; -1 before
};

}  // namespace ftquad::rl
