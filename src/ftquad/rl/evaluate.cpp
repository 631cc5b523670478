#include "ftquad/rl/evaluate.h"

#include "ftquad/common/error.h"
#include "ftquad/rl/episodes.h"

namespace ftquad::rl {

EvalResult evaluate(const LoadedPolicy& policy, const Config& env_cfg, const EvalOptions& o) {
  if (o.episodes < 1) throw InputError("--episodes must be at least 1");
  if (!(o.seconds > 0)) throw InputError("--seconds must be positive");
  EpisodeSetup setup;
  setup.end_time = o.seconds;
  const EnvSpec spec = EnvSpec::from_config(env_cfg);
  const auto records = run_episodes(policy, spec, std::vector<EpisodeSetup>(o.episodes, setup), o.threads, o.seed);
  EvalResult r;
  r.episodes = o.episodes;
  r.seconds = o.seconds;
  double alive_steps = 0, velocity_sum = 0;
  for (const auto& e : records) {
    const int steps = e.steps_before + e.steps_after;
    alive_steps += steps;
    velocity_sum += e.velocity_before * e.steps_before + e.velocity_after * e.steps_after;
    r.mean_return += e.ret / o.episodes;
    r.survival += (e.fall_time < 0) / static_cast<double>(o.episodes);
    r.episode_length_s += steps * spec.task.control_dt() / o.episodes;
  }
  r.forward_velocity = alive_steps > 0 ? velocity_sum / alive_steps : 0;
  return r;
}

}  // namespace ftquad::rl
