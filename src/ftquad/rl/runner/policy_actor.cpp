#include "ftquad/rl/runner/policy_actor.h"

#include <algorithm>
#include <cstring>

#include "ftquad/common/error.h"
#include "ftquad/env/layout.h"
#include "ftquad/rl/algorithm/env_tensors.h"
#include "ftquad/rl/algorithm/method.h"

namespace ftquad::rl {

namespace {

// The policy's actions for every env, in chunks: LibTorch's CPU kernels ran ~4x slower per
// sample on a thousand histories at once than on a hundred (63k against 17k samples/s,
// measured with `ftquad eval --protocol survival` at 129 and 1200 robots), the cache's doing.
constexpr int64_t kActChunk = 256;

// InputError when the policy's inputs do not match what `env` gives (the privileged input
// too where mu is used).
void check_policy_fits(const LoadedPolicy& policy, const VecEnv& env, bool uses_mu) {
  const auto& net = policy.agent->spec();
  if (env.obs_dim() != net.obs_dim || env.spec().task.history != net.history ||
      (uses_mu && env.privileged_dim() != net.privileged_dim))
    throw InputError(
        "the policy expects " + net.describe() + ", but the env gives obs=" + std::to_string(env.obs_dim()) +
        " privileged=" + std::to_string(env.privileged_dim()) + " history=" + std::to_string(env.spec().task.history));
}

// The chunk's failure split (latents.h): z_hat, mu's zero-flag latent z0, the failure
// direction u for `flags` [B] and z_hat's coordinate s along it.
struct FailureSplit {
  torch::Tensor z_hat, z0, u, s;
};

FailureSplit failure_split(AgentImpl& agent, const torch::Tensor& history, const torch::Tensor& priv,
                           const torch::Tensor& flags, int64_t flag_at) {
  auto with_flag = [&](const torch::Tensor& f) {
    torch::Tensor p = priv.clone();
    p.select(1, flag_at).copy_(f);
    return agent.z(agent.priv_norm->forward(p));
  };
  FailureSplit out;
  out.z_hat = agent.z_hat(agent.obs_norm->forward(history));
  out.z0 = with_flag(torch::zeros_like(flags));
  out.u = with_flag(flags) - out.z0;
  out.s = ((out.z_hat - out.z0) * out.u).sum(-1) / (out.u * out.u).sum(-1).clamp_min(1e-12);
  return out;
}

int64_t failure_flag_offset(const VecEnv& env) {
  for (const Slice& s : privileged_layout(env.spec().terrain.num_points(), env.spec().task.commands))
    if (s.name == "failure_flag") return s.offset;
  throw InputError("the privileged input has no failure flag");
}

void require_teacher_and_student(const LoadedPolicy& policy) {
  if (!policy.has_teacher || !trains_student(method_of(policy.config)))
    throw InputError("this needs a student with its teacher's mu: a [JT] or [SS] training checkpoint");
}

}  // namespace

Actor policy_actor(const LoadedPolicy& policy) {
  return [policy](const VecEnv& env, float* actions) {
    check_policy_fits(policy, env, !policy.student);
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

LatentProbe latent_probe(const LoadedPolicy& policy) {
  require_teacher_and_student(policy);
  return [policy](const VecEnv& env, const std::vector<int>& flags, Latents& out, float* actions) {
    check_policy_fits(policy, env, true);
    torch::NoGradGuard no_grad;
    Agent agent = policy.agent;
    const int64_t n = env.num_envs(), d = agent->spec().latent, flag_at = failure_flag_offset(env);
    out.dim = static_cast<int>(d);
    out.z.resize(n * d), out.z_hat.resize(n * d), out.failure.resize(n);
    const auto obs = obs_tensor(env), history = history_tensor(env), priv = privileged_tensor(env);
    const auto flag = torch::tensor(std::vector<float>(flags.begin(), flags.end()));
    for (int64_t b = 0; b < n; b += kActChunk) {
      const int64_t e = std::min<int64_t>(n, b + kActChunk);
      const auto p = priv.slice(0, b, e);
      const FailureSplit f = failure_split(*agent, history.slice(0, b, e), p, flag.slice(0, b, e), flag_at);
      const auto z = agent->z(agent->priv_norm->forward(p)).contiguous();
      std::memcpy(out.z.data() + b * d, z.data_ptr<float>(), sizeof(float) * z.numel());
      std::memcpy(out.z_hat.data() + b * d, f.z_hat.contiguous().data_ptr<float>(), sizeof(float) * z.numel());
      std::memcpy(out.failure.data() + b, f.s.contiguous().data_ptr<float>(), sizeof(float) * (e - b));
      const auto a = agent->action_mean(agent->obs_norm->forward(obs.slice(0, b, e)), f.z_hat).contiguous();
      std::memcpy(actions + b * env.action_dim(), a.data_ptr<float>(), sizeof(float) * a.numel());
    }
  };
}

Actor true_failure_actor(const LoadedPolicy& policy) {
  require_teacher_and_student(policy);
  return [policy](const VecEnv& env, float* actions) {
    check_policy_fits(policy, env, true);
    torch::NoGradGuard no_grad;
    Agent agent = policy.agent;
    const int64_t flag_at = failure_flag_offset(env);
    const auto obs = obs_tensor(env), history = history_tensor(env), priv = privileged_tensor(env);
    for (int64_t b = 0; b < env.num_envs(); b += kActChunk) {
      const int64_t e = std::min<int64_t>(env.num_envs(), b + kActChunk);
      const auto p = priv.slice(0, b, e), flags = p.select(1, flag_at);
      const FailureSplit f = failure_split(*agent, history.slice(0, b, e), p, flags, flag_at);
      const auto failed = (flags > 0).to(torch::kFloat32).unsqueeze(-1);
      const auto latent = f.z_hat + failed * (1 - f.s).unsqueeze(-1) * f.u;
      const torch::Tensor a = agent->action_mean(agent->obs_norm->forward(obs.slice(0, b, e)), latent).contiguous();
      std::memcpy(actions + b * env.action_dim(), a.data_ptr<float>(), sizeof(float) * a.numel());
    }
  };
}

}  // namespace ftquad::rl
