#pragma once
// PPO as rsl_rl runs it (clipped surrogate, clipped value loss, entropy bonus, minibatch
// epochs, adaptive learning rate on a KL target, gradient-norm clipping), extended with the
// paper's joint training: the policy acts on alpha z_hat + (1 - alpha) z and the loss gains
// beta ||z - z_hat||^2.
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/rl/algorithm/learner.h"
#include "ftquad/rl/modules/networks.h"
#include "ftquad/rl/parallel/data_parallel.h"
#include "ftquad/rl/storage/rollout.h"

namespace ftquad::rl {

// How an epoch splits the rollout: by sample (rsl_rl's feed-forward storage), or by env
// with all its steps (rsl_rl's recurrent storage), which lets phi share the work of an
// env's overlapping windows (Adaptor::forward_windows).
enum class MinibatchBy { kSample, kEnv };

// ppo.* (its defaults: configs/defaults.yaml).
struct PpoSpec {
  int steps_per_env{}, epochs{}, minibatches{};
  MinibatchBy minibatch_by{};
  double learning_rate{}, desired_kl{}, lr_min{}, lr_max{};
  bool adaptive_lr{}, clip_value{};
  double clip{}, value_coef{}, entropy_coef{}, gamma{}, lambda{}, max_grad_norm{};
  // > 0: phi's gradient is clipped to this norm apart from the rest, so that its adaptation
  // loss no longer scales pi's step; 0: every parameter clipped together (rsl_rl's).
  double phi_max_grad_norm{};
  // > 0: a minibatch whose KL exceeds this ends the update before its step (a guard for the
  // hand-over); 0: off.
  double kl_stop{};

  static PpoSpec from_config(const Config& cfg);
};

// How the latent is formed and how much the adaptation loss weighs.
struct JointWeights {
  double alpha = 0, beta = 0;
  bool adaptation_moves_mu = false;  // false: z is a fixed target of the adaptation loss
  // Regularized online adaptation (Fu et al.'s): the loss gains this x ||z - sg(z_hat)||^2,
  // pulling mu toward what the student can estimate (phi is not moved by it).
  double regularization = 0;
};

// One epoch's minibatches of flat sample indices t * envs + i, in random order; a remainder
// that does not fill a minibatch sits the epoch out. Throws InputError if a minibatch would
// be empty.
std::vector<torch::Tensor> draw_minibatches(int64_t steps, int64_t envs, int count, MinibatchBy by);

// Log-density of actions x under the diagonal Gaussian (mean, exp(log_std)), summed over
// the action dimensions.
torch::Tensor gaussian_log_prob(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& log_std);

// The adaptation loss ||z - z_hat||^2, mean over the batch.
torch::Tensor adaptation_loss(const torch::Tensor& z, const torch::Tensor& z_hat);

// With several ranks (dp), advantages are normalised over all ranks' samples and every
// minibatch's gradients, KL and losses are averaged over the ranks before the step.
class Ppo : public Learner {
 public:
  Ppo(Agent agent, const PpoSpec& spec, const DataParallel& dp = single_process());

  // The storage for rollouts of `envs` envs; with_history for [JT], whose phi acts and learns.
  void init_storage(int64_t envs, bool with_history);
  // The latent's blend and the adaptation loss's weight, for the next rollout and its update
  // ([T]: the defaults, pi on z alone).
  void set_weights(const JointWeights& w) { weights_ = w; }
  bool needs_history() const override { return storage_ && storage_->history; }
  // Samples pi(o, alpha z_hat + (1 - alpha) z) and stores the step with its value. The
  // normalisers stay fixed through the rollout and take its observations in
  // compute_returns(), so that an observation has one normalised value in every window.
  torch::Tensor act(const StepInputs& in) override;
  void process_step(const torch::Tensor& reward, const torch::Tensor& done, const torch::Tensor& timeout) override;
  void compute_returns(const StepInputs& last) override;
  UpdateStats update() override { return update(*storage_, weights_); }

  // The update on any rollout. Needs r.advantages/returns (compute_gae). Uses r.history
  // when alpha or beta > 0.
  UpdateStats update(const Rollout& r, const JointWeights& w);
  torch::optim::Adam& optimizer() { return optimizer_; }
  double learning_rate() const { return lr_; }
  void set_learning_rate(double lr);
  const PpoSpec& spec() const { return spec_; }

 private:
  // The student's history [N, H, obs] normalised where the rows and phi read it (restarted:
  // null at a rollout's first step).
  torch::Tensor normalised_history(const torch::Tensor& history, const uint8_t* restarted);

  Agent agent_;
  PpoSpec spec_;
  torch::optim::Adam optimizer_;
  double lr_;
  const DataParallel* dp_;
  JointWeights weights_;
  std::vector<torch::Tensor> not_phi_;  // every parameter but phi's, for phi's own clip
  std::unique_ptr<Rollout> storage_;
  torch::Tensor raw_obs_, raw_priv_;  // [T, N, ...] the rollout's inputs before normalisation
  torch::Tensor log_std_;             // at the rollout's start
  int64_t step_ = 0;                  // the next step's index in the rollout
};

}  // namespace ftquad::rl
