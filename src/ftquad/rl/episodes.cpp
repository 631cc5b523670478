#include "ftquad/rl/episodes.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ftquad/common/error.h"
#include "ftquad/env/layout.h"
#include "ftquad/env/observation.h"
#include "ftquad/rl/env_tensors.h"

namespace ftquad::rl {

namespace {

double heading(const VecEnv& env, int i) {
  return yaw_of(env.data(i)->qpos + env.scene().robot().root_qpos + 3);  // w, x, y, z
}

// The (level, column) of the tile (or lane) under env i's base; -1 each off the tiles.
std::array<int, 2> tile_under(const VecEnv& env, int i) {
  const mjtNum* p = env.data(i)->qpos + env.scene().robot().root_qpos;
  return env.terrain().tile_at(p[0], p[1]);
}

double wrapped_degrees(double radians) { return std::abs(std::remainder(radians, 2 * M_PI)) * 180.0 / M_PI; }

double first_failure_time(const FailureState& f) {
  double t = -1;
  for (int k = 0; k < f.count; ++k)
    if (t < 0 || f.events[k].time < t) t = f.events[k].time;
  return t;
}

// The policy's actions for every env, in chunks: LibTorch's CPU kernels ran ~4x slower per
// sample on a thousand histories at once than on a hundred (63k against 17k samples/s,
// measured with `ftquad eval --protocol survival` at 129 and 1200 robots), the cache's doing.
constexpr int64_t kActChunk = 256;

torch::Tensor act(Agent& agent, const VecEnv& env, bool student) {
  const auto obs = obs_tensor(env), history = history_tensor(env), priv = privileged_tensor(env);
  std::vector<torch::Tensor> parts;
  for (int64_t b = 0; b < env.num_envs(); b += kActChunk) {
    const int64_t e = std::min<int64_t>(env.num_envs(), b + kActChunk);
    parts.push_back(agent->act(obs.slice(0, b, e), history.slice(0, b, e), priv.slice(0, b, e), student));
  }
  return torch::cat(parts).contiguous();
}

void run_batch(const LoadedPolicy& policy, EnvSpec spec, const EpisodeSetup* setups, EpisodeRecord* records, int n,
               int threads, unsigned long seed, EpisodeRunStats* stats, const StepObserver& observe) {
  double end_max = 0;
  for (int i = 0; i < n; ++i) end_max = std::max(end_max, setups[i].end_time);
  spec.task.episode_length_s = end_max + 1.0;  // episodes end by their end time, never by a time-out
  VecEnv env(spec, n, threads, seed);
  check_policy_fits(policy, env);
  for (int i = 0; i < n; ++i) {
    env.set_tile(i, setups[i].level, setups[i].column);
    env.set_failures(i, setups[i].failures);
    env.set_command(i, setups[i].command);
  }
  env.reset();

  const double dt = spec.task.control_dt();
  std::vector<char> live(n, 1), seen_failure(n, 0);
  std::vector<double> yaw_last(n), yaw_failure(n), v_before(n, 0), v_after(n, 0);
  std::vector<std::array<int, 2>> tile_failure(n);
  // Tracking: the command each env saw for the step, and the measured velocities it is held
  // against (the privileged input's base velocities, body frame).
  const bool commands = spec.task.commands.enabled;
  std::vector<Command> asked(n);
  int lin_at = 0, ang_at = 0;
  for (const Slice& s : privileged_layout(spec.terrain.num_points(), spec.task.commands)) {
    if (s.name == "base_linear_velocity") lin_at = s.offset;
    if (s.name == "base_angular_velocity") ang_at = s.offset;
  }
  std::vector<int> tracked_before(n, 0), tracked_after(n, 0);
  for (int i = 0; i < n; ++i) {
    records[i] = EpisodeRecord();
    records[i].failure_time = first_failure_time(env.failures(i));
    yaw_last[i] = heading(env, i);
  }
  const auto start = std::chrono::steady_clock::now();
  const int steps = static_cast<int>(std::ceil(end_max / dt - 1e-9));
  torch::NoGradGuard no_grad;
  int live_count = n;
  Agent agent = policy.agent;  // a shared handle; act() is not const
  for (int k = 1; k <= steps && live_count > 0; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n && commands; ++i) asked[i] = env.command(i);
    const auto action = act(agent, env, policy.student);
    const auto t1 = std::chrono::steady_clock::now();
    env.step(action.data_ptr<float>());
    if (stats) {
      stats->act_seconds += std::chrono::duration<double>(t1 - t0).count();
      stats->env_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    }
    const double t = k * dt;
    if (stats) stats->env_steps += n;
    if (observe) observe(env, t);
    for (int i = 0; i < n; ++i) {
      if (!live[i]) continue;
      EpisodeRecord& r = records[i];
      const bool fell = env.done()[i] && !env.timeout()[i];
      const bool after = r.failure_time >= 0 && t - dt >= r.failure_time - 1e-9;
      r.ret += env.reward()[i];
      (after ? v_after[i] : v_before[i]) += env.forward_velocity()[i];
      ++(after ? r.steps_after : r.steps_before);
      if (after) r.velocity_trace.push_back(env.forward_velocity()[i]);
      if (!fell) {  // after a fall the env has already reset
        yaw_last[i] = heading(env, i);
        if (commands) {
          const float* p = env.privileged() + static_cast<size_t>(i) * env.privileged_dim();
          const Command measured = {p[lin_at], p[lin_at + 1], p[ang_at + 2]};
          Command& error = after ? r.error_after : r.error_before;
          for (int k = 0; k < kCommandDim; ++k) error[k] += std::abs(measured[k] - asked[i][k]);
          ++(after ? tracked_after : tracked_before)[i];
        }
        const auto tile = tile_under(env, i);
        r.level_at_end = tile[0];
        if (seen_failure[i] && r.left_tile_time < 0 && tile != tile_failure[i]) r.left_tile_time = t;
      }
      if (r.failure_time >= 0 && !seen_failure[i] && t >= r.failure_time - 1e-9) {
        seen_failure[i] = 1;
        yaw_failure[i] = yaw_last[i];
        tile_failure[i] = fell ? std::array<int, 2>{-1, -1} : tile_under(env, i);
        r.level_at_failure = tile_failure[i][0];
      }
      if (fell) r.fall_time = t;
      if (fell || t >= setups[i].end_time - 1e-9) {
        live[i] = 0;
        --live_count;
        if (seen_failure[i]) r.heading_drift_deg = wrapped_degrees(yaw_last[i] - yaw_failure[i]);
      }
    }
  }
  if (stats) stats->seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (int i = 0; i < n; ++i) {
    EpisodeRecord& r = records[i];
    r.velocity_before = r.steps_before ? v_before[i] / r.steps_before : 0;
    r.velocity_after = r.steps_after ? v_after[i] / r.steps_after : 0;
    for (int k = 0; k < kCommandDim; ++k) {
      if (tracked_before[i]) r.error_before[k] /= tracked_before[i];
      if (tracked_after[i]) r.error_after[k] /= tracked_after[i];
    }
  }
}

}  // namespace

void check_policy_fits(const LoadedPolicy& policy, const VecEnv& env) {
  const auto& net = policy.agent->spec();
  if (env.obs_dim() != net.obs_dim || env.spec().task.history != net.history ||
      (!policy.student && env.privileged_dim() != net.privileged_dim))
    throw InputError("the policy expects " + net.describe() + ", but the env gives obs=" + std::to_string(env.obs_dim()) +
                     " privileged=" + std::to_string(env.privileged_dim()) + " history=" + std::to_string(env.spec().task.history));
}

std::vector<EpisodeRecord> run_episodes(const LoadedPolicy& policy, EnvSpec spec, const std::vector<EpisodeSetup>& setups,
                                        int threads, unsigned long seed, EpisodeRunStats* stats, const StepObserver& observe) {
  if (setups.empty()) throw InputError("no episodes to run");
  std::vector<EpisodeRecord> records(setups.size());
  for (size_t begin = 0, batch = 0; begin < setups.size(); begin += kMaxBatch, ++batch) {
    const int n = static_cast<int>(std::min<size_t>(kMaxBatch, setups.size() - begin));
    run_batch(policy, spec, setups.data() + begin, records.data() + begin, n, threads, seed + batch, stats, observe);
  }
  return records;
}

}  // namespace ftquad::rl
