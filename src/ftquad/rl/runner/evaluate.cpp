#include "ftquad/rl/runner/evaluate.h"

#include "ftquad/common/error.h"
#include "ftquad/env/episodes.h"
#include "ftquad/rl/runner/policy_actor.h"

namespace ftquad::rl {

EvalResult evaluate(const LoadedPolicy& policy, const Config& env_cfg, const EvalOptions& o) {
  if (o.episodes < 1) throw InputError("--episodes must be at least 1");
  if (!(o.seconds > 0)) throw InputError("--seconds must be positive");
  EpisodeSetup setup;
  setup.end_time = o.seconds;
  const EnvSpec spec = EnvSpec::from_config(env_cfg);
  SumsWatcher sums(o.episodes);  // with failures on: train.eval.failures
  run_episodes(policy_actor(policy), spec, std::vector<EpisodeSetup>(o.episodes, setup), o.threads, o.seed, sums);
  EvalResult r;
  r.episodes = o.episodes;
  r.seconds = o.seconds;
  double alive_steps = 0, velocity_sum = 0;
  for (const auto& e : sums.sums()) {
    const int steps = e.steps_before + e.steps_after;
    alive_steps += steps;
    velocity_sum +=
        e.velocity_before() * e.steps_before + e.velocity_after() * e.steps_after;  // as the mean velocities were kept
    r.mean_return += e.ret / o.episodes;
    r.survival += !e.fell / static_cast<double>(o.episodes);
    r.episode_length_s += steps * spec.task.control_dt() / o.episodes;
  }
  r.forward_velocity = alive_steps > 0 ? velocity_sum / alive_steps : 0;
  return r;
}

}  // namespace ftquad::rl
