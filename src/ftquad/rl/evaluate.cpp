#include "ftquad/rl/evaluate.h"

#include <cmath>
#include <vector>

#include "ftquad/common/error.h"
#include "ftquad/env/vec_env.h"
#include "ftquad/rl/env_tensors.h"

namespace ftquad::rl {

EvalResult evaluate(const LoadedPolicy& policy, Config env_cfg, const EvalOptions& o) {
  if (o.episodes < 1) throw InputError("--episodes must be at least 1");
  if (!(o.seconds > 0)) throw InputError("--seconds must be positive");
  env_cfg.set("env.episode_length_s", YAML::Node(o.seconds));
  VecEnv env(EnvSpec::from_config(env_cfg), o.episodes, o.threads, o.seed);
  Agent agent = policy.agent;
  const auto& net = agent->spec();
  if (env.obs_dim() != net.obs_dim || env.spec().task.history != net.history ||
      (!policy.student && env.privileged_dim() != net.privileged_dim))
    throw InputError("the policy expects " + net.describe() + ", but the env gives obs=" + std::to_string(env.obs_dim()) +
                     " privileged=" + std::to_string(env.privileged_dim()) + " history=" + std::to_string(env.spec().task.history));

  const int n = o.episodes;
  const int steps = static_cast<int>(std::lround(o.seconds / env.spec().task.control_dt()));
  std::vector<char> alive(n, 1), ended(n, 0);
  std::vector<double> ret(n, 0), alive_steps(n, 0);
  double velocity_sum = 0;
  torch::NoGradGuard no_grad;
  for (int t = 0; t < steps; ++t) {
    const auto action = agent->act(obs_tensor(env), history_tensor(env), privileged_tensor(env), policy.student).contiguous();
    env.step(action.data_ptr<float>());
    for (int i = 0; i < n; ++i) {
      if (ended[i]) continue;
      ret[i] += env.reward()[i];
      alive_steps[i] += 1;
      velocity_sum += env.forward_velocity()[i];
      if (env.done()[i]) {
        ended[i] = 1;
        alive[i] = env.timeout()[i];
      }
    }
  }
  EvalResult r;
  r.episodes = n;
  r.seconds = o.seconds;
  double alive_total = 0;
  for (int i = 0; i < n; ++i) {
    alive_total += alive_steps[i];
    r.mean_return += ret[i] / n;
    r.survival += alive[i] / static_cast<double>(n);
    r.episode_length_s += alive_steps[i] * env.spec().task.control_dt() / n;
  }
  r.forward_velocity = alive_total > 0 ? velocity_sum / alive_total : 0;
  return r;
}

}  // namespace ftquad::rl
