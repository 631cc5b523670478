#include "ftquad/env/episodes.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

namespace {

void run_batch(const Actor& act, EnvSpec spec, const EpisodeSetup* setups, size_t first, int n, int threads,
               unsigned long seed, EpisodeWatcher& watcher, EpisodeRunStats* stats, const StepObserver& observe) {
  double end_max = 0;
  for (int i = 0; i < n; ++i) end_max = std::max(end_max, setups[i].end_time);
  spec.task.episode_length_s = end_max + 1.0;  // episodes end by their end time, never by a time-out
  VecEnv env(spec, n, threads, seed);
  for (int i = 0; i < n; ++i) {
    env.set_tile(i, setups[i].level, setups[i].column);
    env.set_failures(i, setups[i].failures);
    env.set_command(i, setups[i].command);
  }
  env.reset();
  for (int i = 0; i < n; ++i) watcher.start(env, i, first + i);

  const double dt = spec.task.control_dt();
  std::vector<char> live(n, 1);
  std::vector<float> actions(static_cast<size_t>(n) * env.action_dim());
  const auto start = std::chrono::steady_clock::now();
  const int steps = static_cast<int>(std::ceil(end_max / dt - 1e-9));
  int live_count = n;
  for (int k = 1; k <= steps && live_count > 0; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    act(env, actions.data());
    const auto t1 = std::chrono::steady_clock::now();
    env.step(actions.data());
    if (stats) {
      stats->act_seconds += std::chrono::duration<double>(t1 - t0).count();
      stats->env_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      stats->env_steps += n;
    }
    const double t = k * dt;
    if (observe) observe(env, t);
    for (int i = 0; i < n; ++i) {
      if (!live[i]) continue;
      const bool fell = env.done()[i] && !env.timeout()[i];
      const bool ends = fell || t >= setups[i].end_time - 1e-9;
      watcher.step(env, i, first + i, t, fell, ends);
      if (ends) {
        live[i] = 0;
        --live_count;
      }
    }
  }
  if (stats) stats->seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void SumsWatcher::start(const VecEnv& env, int i, size_t episode) {
  sums_[episode].failure_time = env.failures(i).first_time();
}

void SumsWatcher::step(const VecEnv& env, int i, size_t episode, double t, bool fell, bool) {
  add(env, i, episode, t, fell);
}

bool SumsWatcher::add(const VecEnv& env, int i, size_t episode, double t, bool fell) {
  EpisodeSums& s = sums_[episode];
  const bool after = step_after_failure(t, env.spec().task.control_dt(), s.failure_time);
  s.ret += env.reward()[i];
  (after ? s.v_after : s.v_before) += env.forward_velocity()[i];
  ++(after ? s.steps_after : s.steps_before);
  s.fell = s.fell || fell;
  return after;
}

void run_episodes(const Actor& act, EnvSpec spec, const std::vector<EpisodeSetup>& setups, int threads,
                  unsigned long seed, EpisodeWatcher& watcher, EpisodeRunStats* stats, const StepObserver& observe) {
  if (setups.empty()) throw InputError("no episodes to run");
  for (size_t begin = 0, batch = 0; begin < setups.size(); begin += kMaxBatch, ++batch) {
    const int n = static_cast<int>(std::min<size_t>(kMaxBatch, setups.size() - begin));
    run_batch(act, spec, setups.data() + begin, begin, n, threads, seed + batch, watcher, stats, observe);
  }
}

EpisodeTotals run_fixed_episodes(const Actor& act, const EnvSpec& spec, const FixedEpisodes& o) {
  EpisodeSetup setup;
  setup.end_time = o.seconds;
  SumsWatcher sums(o.episodes);
  run_episodes(act, spec, std::vector<EpisodeSetup>(o.episodes, setup), o.threads, o.seed, sums);
  EpisodeTotals r;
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

}  // namespace ftquad
