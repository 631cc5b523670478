#include "ftquad/rl/storage/rollout.h"

namespace ftquad::rl {

Rollout::Rollout(int64_t steps, int64_t envs, const NetSpec& spec, bool with_history) {
  obs = torch::zeros({steps, envs, spec.obs_dim});
  priv = torch::zeros({steps, envs, spec.privileged_dim});
  if (with_history) history = std::make_unique<HistoryRows>(steps, envs, spec.history, spec.obs_dim);
  actions = torch::zeros({steps, envs, spec.action_dim});
  mean = torch::zeros({steps, envs, spec.action_dim});
  log_prob = torch::zeros({steps, envs});
  values = torch::zeros({steps, envs});
  rewards = torch::zeros({steps, envs});
  dones = torch::zeros({steps, envs});
  std = torch::ones({spec.action_dim});
}

HistoryRows::HistoryRows(int64_t steps, int64_t envs, int64_t history, int64_t obs_dim)
    : steps_(steps), envs_(envs), history_(history), obs_dim_(obs_dim), count_(envs, 0), newest_(steps * envs, 0) {
  buffer_ = torch::zeros({envs, steps * history, obs_dim});
}

void HistoryRows::record(int64_t t, const torch::Tensor& history, const uint8_t* restarted) {
  const int64_t N = envs_, H = history_, dim = obs_dim_;
  TORCH_CHECK(t >= 0 && t < steps_ && history.sizes() == torch::IntArrayRef({N, H, dim}),
              "HistoryRows::record: step or history shape out of range");
  if (t == 0) std::fill(count_.begin(), count_.end(), 0);
  const auto h = history.contiguous();
  const float* src = h.data_ptr<float>();
  float* buffer = buffer_.data_ptr<float>();
  for (int64_t i = 0; i < N; ++i) {
    const float* env_history = src + i * H * dim;
    float* env_rows = buffer + i * steps_ * H * dim;
    if (t == 0 || restarted[i]) {
      std::copy(env_history, env_history + H * dim, env_rows + count_[i] * dim);
      count_[i] += H;
    } else {
      std::copy(env_history + (H - 1) * dim, env_history + H * dim, env_rows + count_[i] * dim);
      count_[i] += 1;
    }
    newest_[t * N + i] = count_[i] - 1;
  }
}

int64_t HistoryRows::rows() const {
  int64_t total = 0;
  for (int64_t c : count_) total += c;
  return total;
}

HistoryRows::Windows HistoryRows::windows(const torch::Tensor& samples) const {
  const auto idx = samples.to(torch::kLong).contiguous();
  const int64_t* sample = idx.data_ptr<int64_t>();
  const int64_t B = idx.numel();
  std::vector<int64_t> offset(envs_, -1);  // env's first row in the output; -1: not used
  int64_t L = 0;
  for (int64_t b = 0; b < B; ++b) {
    const int64_t i = sample[b] % envs_;
    if (offset[i] < 0) offset[i] = L, L += count_[i];
  }
  Windows w{torch::empty({L, obs_dim_}), torch::empty({B}, torch::kLong)};
  const float* buffer = buffer_.data_ptr<float>();
  float* rows = w.rows.data_ptr<float>();
  for (int64_t i = 0; i < envs_; ++i)
    if (offset[i] >= 0) {
      const float* env_rows = buffer + i * steps_ * history_ * obs_dim_;
      std::copy(env_rows, env_rows + count_[i] * obs_dim_, rows + offset[i] * obs_dim_);
    }
  int64_t* starts = w.starts.data_ptr<int64_t>();
  for (int64_t b = 0; b < B; ++b) starts[b] = offset[sample[b] % envs_] + newest_[sample[b]] - history_ + 1;
  return w;
}

torch::Tensor bootstrap_timeouts(const torch::Tensor& rewards, const torch::Tensor& values,
                                 const torch::Tensor& timeouts, double gamma) {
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
