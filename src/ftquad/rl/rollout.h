#pragma once
// Rollout storage for one PPO iteration ([T steps, N envs, ...] tensors) and GAE.
#include <torch/torch.h>

#include "ftquad/rl/networks.h"

namespace ftquad::rl {

struct Rollout {
  // Inputs as the networks saw them (normalised at acting time).
  torch::Tensor obs, priv, history;  // [T, N, obs], [T, N, priv], [T, N, H, obs] (undefined if unused)
  torch::Tensor actions, mean;       // [T, N, A]
  torch::Tensor log_prob, values, rewards, dones;  // [T, N]; rewards already hold time-out bootstraps
  torch::Tensor std;                 // [A], the state-independent std at acting time
  torch::Tensor advantages, returns;  // [T, N], filled by compute_gae

  Rollout(int64_t steps, int64_t envs, const NetSpec& spec, bool with_history);
  int64_t steps() const { return rewards.size(0); }
  int64_t envs() const { return rewards.size(1); }
};

// A time-out is not a terminal state: its reward gains gamma times the value (rsl_rl's
// approximation: the value of the state the last action was taken in).
torch::Tensor bootstrap_timeouts(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& timeouts,
                                 double gamma);

// Generalised advantage estimation. dones[t] = 1 where the episode ended at step t (fall or
// time-out; a time-out's value is already folded into rewards[t], as rsl_rl does).
// values [T, N], last_value [N] (value of the state after the last step).
void compute_gae(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& dones,
                 const torch::Tensor& last_value, double gamma, double lambda, torch::Tensor& advantages,
                 torch::Tensor& returns);

}  // namespace ftquad::rl
