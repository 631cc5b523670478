#pragma once
// The VecEnv's buffers as LibTorch tensors, without copies. Valid until the env's next step;
// the networks only read them.
#include <torch/torch.h>

#include "ftquad/env/vec_env.h"

namespace ftquad::rl {

inline torch::Tensor obs_tensor(const VecEnv& env) {
  return torch::from_blob(const_cast<float*>(env.obs()), {env.num_envs(), env.obs_dim()});
}

inline torch::Tensor privileged_tensor(const VecEnv& env) {
  return torch::from_blob(const_cast<float*>(env.privileged()), {env.num_envs(), env.privileged_dim()});
}

// [N, H, obs], oldest first: a strided view into the env's history ring.
inline torch::Tensor history_tensor(const VecEnv& env) {
  const HistoryView h = env.history();
  return torch::from_blob(const_cast<float*>(h.data), {env.num_envs(), h.length, h.dim},
                          {h.env_stride, h.step_stride, 1});
}

}  // namespace ftquad::rl
