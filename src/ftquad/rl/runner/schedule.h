#pragma once
// The joint-training schedule of alpha and beta. alpha stays 0 (the policy acts on the
// teacher's z) until the policy controls well: every criterion holds for `hold` iterations in
// a row. The return criterion (off by default) waits for the walk itself: the mean return of
// the episodes that ended is at least `return_share` of what an episode earns walking at
// the target with no penalty (the forward term's scale x v* x the episode length). Then alpha rises linearly to 1 while
// beta goes from beta_start to beta_end with it; from then on only z_hat drives the policy. The paper's alpha
// "gradually increases with the progression of training", so by default (kBudget) the ramp ends at a fraction of the
// frame budget B; kIterations ramps over a fixed number of iterations instead (docs/learning.md).
#include <cstdint>
#include <string>

#include "ftquad/common/config.h"

namespace ftquad::rl {

enum class RampKind { kBudget, kIterations };
RampKind parse_ramp_kind(const std::string& name);  // budget | iterations

struct ScheduleSpec {
  double episode_length_s{}, forward_velocity{};
  double return_share{};  // 0: no return criterion
  double walk_return{};   // the forward term's scale x v* x env.episode_length_s
  int hold{};
  RampKind ramp{};
  double ramp_end_fraction{};  // kBudget: alpha reaches 1 at this fraction of B
  int64_t budget_frames{};     // B
  int ramp_iterations{};       // kIterations
  double beta_start{}, beta_end{};
  static ScheduleSpec from_config(const Config& cfg);
};

class JointSchedule {
 public:
  explicit JointSchedule(const ScheduleSpec& spec) : spec_(spec) {}
  // One call per training iteration, with that iteration's statistics (mean return of the
  // episodes that ended, full penalties) and the run's frame count after it.
  void observe(double episode_length_s, double forward_velocity, double mean_return, int64_t frames);
  double alpha() const;
  double beta() const { return spec_.beta_start + (spec_.beta_end - spec_.beta_start) * alpha(); }

  // State, for checkpoints.
  int held() const { return held_; }
  int ramp() const { return ramp_; }
  int64_t ramp_start() const { return ramp_start_; }
  void restore(int held, int ramp, int64_t ramp_start, int64_t frames) {
    held_ = held, ramp_ = ramp, ramp_start_ = ramp_start, frames_ = frames;
  }

 private:
  ScheduleSpec spec_;
  int held_ = 0;             // iterations in a row that met the criterion
  int ramp_ = -1;            // iterations since the ramp began; -1 before
  int64_t ramp_start_ = -1;  // frames when the ramp began; -1 before
  int64_t frames_ = 0;       // frames so far
};

}  // namespace ftquad::rl
