#include "ftquad/rl/runner/policy_actor.h"

#include <algorithm>
#include <cstring>

#include "ftquad/common/error.h"
#include "ftquad/rl/algorithm/env_tensors.h"

namespace ftquad::rl {

namespace {

// The policy's actions for every env, in chunks: LibTorch's CPU kernels ran ~4x slower per
// sample on a thousand histories at once than on a hundred (63k against 17k samples/s,
// measured with `ftquad eval --protocol survival` at 129 and 1200 robots), the cache's doing.
constexpr int64_t kActChunk = 256;

// InputError when the policy's inputs do not match what `env` gives.
void check_policy_fits(const LoadedPolicy& policy, const VecEnv& env) {
  const auto& net = policy.agent->spec();
  if (env.obs_dim() != net.obs_dim || env.spec().task.history != net.history ||
      (!policy.student && env.privileged_dim() != net.privileged_dim))
    throw InputError(
        "the policy expects " + net.describe() + ", but the env gives obs=" + std::to_string(env.obs_dim()) +
        " privileged=" + std::to_string(env.privileged_dim()) + " history=" + std::to_string(env.spec().task.history));
}

}  // namespace

Actor policy_actor(const LoadedPolicy& policy) {
  return [policy](const VecEnv& env, float* actions) {
    check_policy_fits(policy, env);
    torch::NoGradGuard no_grad;
    Agent agent = policy.agent;  // a shared handle; act() is not const
    const auto obs = obs_tensor(env), history = history_tensor(env), priv = privileged_tensor(env);
    for (int64_t b = 0; b < env.num_envs(); b += kActChunk) {
      const int64_t e = std::min<int64_t>(env.num_envs(), b + kActChunk);
      const torch::Tensor a =
          agent->act(obs.slice(0, b, e), history.slice(0, b, e), priv.slice(0, b, e), policy.student).contiguous();
      std::memcpy(actions + b * env.action_dim(), a.data_ptr<float>(), sizeof(float) * a.numel());
    }
  };
}

}  // namespace ftquad::rl
