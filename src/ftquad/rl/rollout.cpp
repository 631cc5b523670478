#include "ftquad/rl/rollout.h"

namespace ftquad::rl {

Rollout::Rollout(int64_t steps, int64_t envs, const NetSpec& spec, bool with_history) {
  obs = torch::zeros({steps, envs, spec.obs_dim});
  priv = torch::zeros({steps, envs, spec.privileged_dim});
  if (with_history) history = torch::zeros({steps, envs, spec.history, spec.obs_dim});
  actions = torch::zeros({steps, envs, spec.action_dim});
  mean = torch::zeros({steps, envs, spec.action_dim});
  log_prob = torch::zeros({steps, envs});
  values = torch::zeros({steps, envs});
  rewards = torch::zeros({steps, envs});
  dones = torch::zeros({steps, envs});
  std = torch::ones({spec.action_dim});
}

torch::Tensor bootstrap_timeouts(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& timeouts,
                                 double gamma) {
  return rewards + gamma * values * timeouts;
}

void compute_gae(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& dones,
                 const torch::Tensor& last_value, double gamma, double lambda, torch::Tensor& advantages,
                 torch::Tensor& returns) {
  advantages = torch::zeros_like(rewards);
  auto gae = torch::zeros_like(last_value);
  auto next_value = last_value;
  for (int64_t t = rewards.size(0) - 1; t >= 0; --t) {
    const auto live = 1.0 - dones[t];
    const auto delta = rewards[t] + gamma * next_value * live - values[t];
    gae = delta + gamma * lambda * live * gae;
    advantages[t] = gae;
    next_value = values[t];
  }
  returns = advantages + values;
}

}  // namespace ftquad::rl
