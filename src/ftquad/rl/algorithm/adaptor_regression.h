#pragma once
// RMA's phase 2, the [SS] baseline's second half: phi alone learns by regression on the
// teacher's latent z, in rollouts that the student drives (DAgger-style) with its
// deterministic action, as deployed. mu, pi and the normalisers stay as phase 1 left them.
#include <torch/torch.h>

#include <memory>

#include "ftquad/rl/algorithm/learner.h"
#include "ftquad/rl/algorithm/ppo.h"
#include "ftquad/rl/modules/networks.h"
#include "ftquad/rl/parallel/data_parallel.h"
#include "ftquad/rl/storage/rollout.h"

namespace ftquad::rl {

struct RegressionSpec {
  int steps_per_env = 24, epochs = 5, minibatches = 4;
  MinibatchBy minibatch_by = MinibatchBy::kEnv;
  double learning_rate = 1e-3;
  // Who drives the rollouts phi learns on: the student (phi's own z_hat: RMA's, as DAgger
  // does) or the teacher (mu's z: behaviour cloning on the states the teacher visits).
  bool teacher_drives = false;
};

class AdaptorRegression : public Learner {
 public:
  AdaptorRegression(Agent agent, const RegressionSpec& spec, const DataParallel& dp = single_process());
  void init_storage(int64_t envs);

  bool needs_history() const override { return true; }
  // pi(o, z_hat); stores the window and z as its target.
  torch::Tensor act(const StepInputs& in) override;
  void process_step(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&) override { ++step_; }
  void compute_returns(const StepInputs&) override { step_ = 0; }  // a regression needs none
  // Epochs of minibatch regression; the stats hold the last epoch's mean loss (over ranks).
  UpdateStats update() override;

  torch::optim::Adam& optimizer() { return optimizer_; }

 private:
  Agent agent_;
  RegressionSpec spec_;
  torch::optim::Adam optimizer_;  // phi's parameters only
  const DataParallel* dp_;
  std::unique_ptr<HistoryRows> history_;
  torch::Tensor z_target_;  // [T, N, latent]
  int64_t step_ = 0;
};

}  // namespace ftquad::rl
