#pragma once
// Rollout storage for one PPO iteration ([T steps, N envs, ...] tensors) and GAE.
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "ftquad/rl/modules/net_spec.h"

namespace ftquad::rl {

// The student's inputs of a rollout without the H-fold repetition of a [T, N, H, obs]
// tensor: each env's observations in order, once each, and each sample's window as the H
// rows ending at its newest observation. A window continues its env's previous one by one
// new row, unless the env's history was refilled (a reset) or the rollout began: then all
// H rows are appended anew, so every window is H consecutive rows of its env.
class HistoryRows {
 public:
  HistoryRows(int64_t steps, int64_t envs, int64_t history, int64_t obs_dim);
  // Step t's windows from `history` [N, H, obs] (as the student sees it); restarted[i] != 0
  // where env i's window does not continue step t - 1's (not read at t = 0).
  void record(int64_t t, const torch::Tensor& history, const uint8_t* restarted);

  // The windows of `samples` (flat indices t * N + i into the rollout's [T, N]): the rows of
  // every env they come from, env after env, and the row each sample's window starts at.
  struct Windows {
    torch::Tensor rows;    // [L, obs]
    torch::Tensor starts;  // [B] int64: window b is rows[starts[b]], ..., rows[starts[b] + H - 1]
  };
  Windows windows(const torch::Tensor& samples) const;
  int64_t rows() const;  // rows held over all envs

 private:
  int64_t steps_, envs_, history_, obs_dim_;
  torch::Tensor buffer_;         // [N, T * H, obs]: room for the worst case, every step restarting
  std::vector<int64_t> count_;   // [N] rows held per env
  std::vector<int64_t> newest_;  // [T * N] the row of each sample's newest observation in its env
};

struct Rollout {
  // Inputs as the networks saw them (normalised at acting time).
  torch::Tensor obs, priv;                         // [T, N, obs], [T, N, priv]
  std::unique_ptr<HistoryRows> history;            // null if unused
  torch::Tensor actions, mean;                     // [T, N, A]
  torch::Tensor log_prob, values, rewards, dones;  // [T, N]; rewards already hold time-out bootstraps
  torch::Tensor std;                               // [A], the state-independent std at acting time
  torch::Tensor advantages, returns;               // [T, N], filled by compute_gae

  Rollout(int64_t steps, int64_t envs, const NetSpec& spec, bool with_history);
  int64_t steps() const { return rewards.size(0); }
  int64_t envs() const { return rewards.size(1); }
};

// A time-out is not a terminal state: its reward gains gamma times the value (rsl_rl's
// approximation: the value of the state the last action was taken in).
torch::Tensor bootstrap_timeouts(const torch::Tensor& rewards, const torch::Tensor& values,
                                 const torch::Tensor& timeouts, double gamma);

// Generalised advantage estimation. dones[t] = 1 where the episode ended at step t (fall or
// time-out; a time-out's value is already folded into rewards[t], as rsl_rl does).
// values [T, N], last_value [N] (value of the state after the last step).
void compute_gae(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& dones,
                 const torch::Tensor& last_value, double gamma, double lambda, torch::Tensor& advantages,
                 torch::Tensor& returns);

}  // namespace ftquad::rl
