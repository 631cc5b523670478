#include "ftquad/rl/runner/evaluate.h"

#include "ftquad/common/error.h"
#include "ftquad/env/episodes.h"
#include "ftquad/rl/runner/policy_actor.h"

namespace ftquad::rl {

namespace {

// Each episode's sums, before and from its failure (with failures on: train.eval.failures).
class Sums : public EpisodeWatcher {
 public:
  explicit Sums(size_t episodes) : episodes(episodes) {}
  void start(const VecEnv& env, int i, size_t e) override { episodes[e].failure_time = env.failures(i).first_time(); }
  void step(const VecEnv& env, int i, size_t e, double t, bool fell, bool) override {
    Episode& s = episodes[e];
    const bool after = step_after_failure(t, env.spec().task.control_dt(), s.failure_time);
    s.ret += env.reward()[i];
    (after ? s.v_after : s.v_before) += env.forward_velocity()[i];
    ++(after ? s.steps_after : s.steps_before);
    s.fell = s.fell || fell;
  }
  struct Episode {
    double failure_time = -1, ret = 0, v_before = 0, v_after = 0;
    int steps_before = 0, steps_after = 0;
    bool fell = false;
  };
  std::vector<Episode> episodes;
};

}  // namespace

EvalResult evaluate(const LoadedPolicy& policy, const Config& env_cfg, const EvalOptions& o) {
  if (o.episodes < 1) throw InputError("--episodes must be at least 1");
  if (!(o.seconds > 0)) throw InputError("--seconds must be positive");
  EpisodeSetup setup;
  setup.end_time = o.seconds;
  const EnvSpec spec = EnvSpec::from_config(env_cfg);
  Sums sums(o.episodes);
  run_episodes(policy_actor(policy), spec, std::vector<EpisodeSetup>(o.episodes, setup), o.threads, o.seed, sums);
  EvalResult r;
  r.episodes = o.episodes;
  r.seconds = o.seconds;
  double alive_steps = 0, velocity_sum = 0;
  for (const auto& e : sums.episodes) {
    const int steps = e.steps_before + e.steps_after;
    const double before = e.steps_before ? e.v_before / e.steps_before : 0, after = e.steps_after ? e.v_after / e.steps_after : 0;
    alive_steps += steps;
    velocity_sum += before * e.steps_before + after * e.steps_after;  // as the mean velocities were kept
    r.mean_return += e.ret / o.episodes;
    r.survival += !e.fell / static_cast<double>(o.episodes);
    r.episode_length_s += steps * spec.task.control_dt() / o.episodes;
  }
  r.forward_velocity = alive_steps > 0 ? velocity_sum / alive_steps : 0;
  return r;
}

}  // namespace ftquad::rl
