#pragma once
// A training run without LibTorch in sight, for the layers above the runner (eval's
// reproduction, the CLI): its spec, its run folder's newest checkpoint, and a call that
// trains it (rl/runner/trainer.h has the runner itself).
#include <atomic>
#include <cstdint>
#include <string>

#include "ftquad/common/config.h"
#include "ftquad/rl/algorithm/method.h"

namespace ftquad::rl {

struct TrainSpec {
  // train.* (defaults: configs/defaults.yaml)
  Method method{};
  int envs{}, threads{};
  unsigned long seed{};
  int64_t frames{};  // teacher and jt budget
  int64_t ss_phase1{}, ss_phase2{};
  std::string ss_teacher;  // checkpoint of a [T] run that stands for phase 1 ("": none)
  bool stagger{};
  int checkpoint_every{};
  std::string progress;
  bool adaptation_moves_mu{};
  double jt_regularization{}, jt_regularization_end{};  // train.jt.regularization: weight, ramp_end_fraction
  int jt_dagger_every{};
  std::string jt_teacher;  // a [T] checkpoint [JT] starts from ("": none)
  int eval_every{}, eval_episodes{};
  double eval_seconds{};
  bool eval_failures{};
  double ss_learning_rate{};
  int ss_epochs{}, ss_minibatches{};
  bool ss_teacher_rollouts{};  // train.ss.rollouts teacher: phase 2 on the teacher's states

  int64_t total_frames() const { return method == Method::kSeparateSupervised ? ss_phase1 + ss_phase2 : frames; }
  // The frames the penalty curriculum runs over: [SS]'s phase 1 (a teacher's training), else the budget.
  int64_t penalty_frames() const { return method == Method::kSeparateSupervised ? ss_phase1 : frames; }
  bool student() const { return trains_student(method); }
  static TrainSpec from_config(const Config& cfg);
};

// The newest checkpoint in run_dir ("" when there is none).
std::string newest_checkpoint(const std::string& run_dir);

// Trains the run of `cfg` in run_dir (resuming from its newest checkpoint when it has one)
// until its budget is spent, `stop` turns true or it has `until` frames (-1: the budget);
// then writes a checkpoint and policy.pt. True when it got to the budget or `until`.
bool train_run(const Config& cfg, const std::string& run_dir, const std::atomic<bool>& stop, int64_t until = -1);

}  // namespace ftquad::rl
