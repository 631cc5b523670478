#pragma once
// The training runner for the three methods, rsl_rl's OnPolicyRunner: the loop, the metrics,
// checkpoints and checks around an algorithm (rl/algorithm/learner.h). [T] a teacher: PPO on z. [JT]
// the paper's joint training: PPO whose pi acts on a blend of z and z_hat, alpha and beta on
// a schedule. [SS] RMA's separate supervised transfer: phase 1 as [T], phase 2 the
// regression of phi on z (rl/algorithm/adaptor_regression.h). Frames are env steps of all envs,
// counted the same way for every method and phase.
//
// A run folder holds config.yaml, metrics.jsonl, a TensorBoard event file,
// checkpoints/iter_NNNNNN.pt (the newest few) and policy.pt (the deployable policy).
#include <torch/torch.h>

#include <atomic>
#include <memory>
#include <string>

#include "ftquad/common/config.h"
#include "ftquad/env/vec_env.h"
#include "ftquad/rl/algorithm/adaptor_regression.h"
#include "ftquad/rl/algorithm/method.h"
#include "ftquad/rl/algorithm/ppo.h"
#include "ftquad/rl/checkpoint/checkpoint.h"
#include "ftquad/rl/modules/networks.h"
#include "ftquad/rl/parallel/data_parallel.h"
#include "ftquad/rl/runner/curriculum.h"
#include "ftquad/rl/runner/metrics.h"
#include "ftquad/rl/runner/penalty_curriculum.h"
#include "ftquad/rl/runner/progress.h"
#include "ftquad/rl/runner/schedule.h"
#include "ftquad/rl/runner/train_run.h"

namespace ftquad::rl {

// What one iteration measured; also one line of metrics.jsonl.
struct IterationStats {
  double collect_s = 0, env_s = 0, act_s = 0, update_s = 0;
  double mean_reward = 0, mean_episode_length = 0, forward_velocity = 0;
  std::array<double, kNumRewardTerms> reward_terms{};
  SimFaultCounts sim_faults{};  // this iteration's, over all ranks' envs
  UpdateStats update;
  double alpha = 0, beta = 0;
  double penalty_weight = 1;  // k of the penalty curriculum
  double regularization = 0;  // train.jt.regularization's weight this iteration
  double dagger_loss = -1;    // phi's regression loss of the iteration's DAgger rollout (-1: none)
  std::string phase;
};

// The deterministic check of the deployable policy.
struct CheckStats {
  double seconds = 0, forward_velocity = 0, survival = 0, mean_return = 0;
};

class Trainer {
 public:
  // A fresh run into an empty (or new) run_dir, or a resume from its newest checkpoint. With
  // several ranks (dp), each steps its own envs; rank 0 alone writes into run_dir, and a
  // resume starts every rank from rank 0's newest checkpoint.
  Trainer(const Config& cfg, const std::string& run_dir, bool resume, const DataParallel& dp = single_process());

  // Trains until the frame budget is spent, `stop` turns true, `max_iterations` more
  // iterations ran or the run has `until` frames (-1: no limit); then writes a checkpoint
  // and policy.pt.
  void run(const std::atomic<bool>& stop, int64_t max_iterations = -1, int64_t until = -1);
  // One iteration: collect, update, metrics line (with `check`: after the update, the
  // deterministic check of the deployable policy, in the same line). No checkpoint.
  void iterate(bool check = false);
  void save();  // checkpoint + policy.pt

  bool finished() const { return state_.frames >= spec_.total_frames(); }
  int64_t iteration() const { return state_.iteration; }
  int64_t frames() const { return state_.frames; }
  Ppo& ppo() { return *ppo_; }
  int64_t curriculum_frames() const { return state_.curriculum_frames; }  // the budget the curricula follow
  int64_t rollout_frames() const {
    return int64_t{ppo_spec_.steps_per_env} * spec_.envs * dp_.world_size();
  }  // all ranks'
  const IterationStats& last() const { return last_; }
  const TrainSpec& spec() const { return spec_; }
  Agent agent() const { return agent_; }
  VecEnv& env() { return *env_; }
  const TerrainCurriculum& curriculum() const { return *curriculum_; }

 private:
  bool adapt_phase() const { return spec_.method == Method::kSeparateSupervised && state_.frames >= spec_.ss_phase1; }
  JointWeights weights() const;
  void collect(Learner& learner);
  const float* learner_reward();  // after env_->step(): the reward PPO learns from
  nlohmann::json metrics_line() const;
  CheckStats check();  // evaluates the deployable policy
  void show_progress();
  // Rank 0's newest checkpoint (its path there) copied into this rank's run_dir; its path.
  std::string receive_checkpoint(const std::string& leader_checkpoint);

  const DataParallel& dp_;
  Config cfg_;
  std::string config_yaml_, run_dir_;
  TrainSpec spec_;
  PpoSpec ppo_spec_;
  std::unique_ptr<VecEnv> env_;
  std::unique_ptr<TerrainCurriculum> curriculum_;
  Agent agent_{nullptr};
  std::unique_ptr<Ppo> ppo_;
  std::unique_ptr<AdaptorRegression> regression_;  // [SS] phase 2
  JointSchedule schedule_;
  PenaltyCurriculum penalties_;
  std::vector<float> learner_reward_;  // the env's reward terms totalled with the penalties weighted by k
  TrainState state_;
  std::unique_ptr<MetricsLog> log_;
  Progress progress_;
  IterationStats last_;
  double last_fps_ = 0;
};

}  // namespace ftquad::rl
