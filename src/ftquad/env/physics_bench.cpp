#include "ftquad/env/physics_bench.h"

#include <chrono>

namespace ftquad {
namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

EnvBenchResult bench_env(VecEnv& env, int threads, double seconds, unsigned long seed) {
  const int n = env.num_envs();
  const int decimation = env.spec().task.decimation;
  const RobotIndex& robot = env.scene().robot();
  const size_t frame_size = static_cast<size_t>(n) * kNumJoints;
  constexpr int kActionFrames = 64;
  std::vector<float> actions(kActionFrames * frame_size);
  Rng rng(seed, 999);
  for (auto& a : actions) a = static_cast<float>(rng.uniform(-1, 1));
  long k = 0;
  auto step_env = [&] { env.step(actions.data() + (k++ % kActionFrames) * frame_size); };
  for (int w = 0; w < 50; ++w) step_env();  // warm-up: robots in motion

  ThreadPool pool(threads);
  std::vector<ModelPtr> models;
  for (int w = 0; w < threads; ++w) models.push_back(env.scene().copy_model());
  std::vector<DataPtr> raw;
  for (int i = 0; i < n; ++i) raw.emplace_back(mj_makeData(env.scene().model()));
  std::vector<float> torques;

  // Each round: copy the envs' states, step the env for a slice of time while recording
  // the torques it applied, then replay those torques with bare mj_step from the copies.
  // Both sides then simulate the same motions; only the env's own work differs.
  constexpr int kRounds = 6;
  const double slice = seconds / (2 * kRounds);
  double env_time = 0, raw_time = 0;
  long env_steps = 0, raw_steps = 0;
  for (int round = 0; round < kRounds; ++round) {
    for (int i = 0; i < n; ++i) mj_copyData(raw[i].get(), env.scene().model(), env.data(i));
    torques.clear();
    const double start = now();
    long steps = 0;
    while (now() - start < slice) {
      const double t0 = now();
      step_env();
      env_time += now() - t0;
      torques.insert(torques.end(), env.torques(), env.torques() + frame_size);
      ++steps;
    }
    env_steps += steps;

    const double t0 = now();
    for (long s = 0; s < steps; ++s) {
      const float* tau = torques.data() + s * frame_size;
      pool.parallel_for(n, [&](int begin, int end, int worker) {
        for (int i = begin; i < end; ++i) {
          mjData* d = raw[i].get();
          for (int j = 0; j < kNumJoints; ++j) robot.set_torque(d, j, tau[i * kNumJoints + j]);
          for (int sub = 0; sub < decimation; ++sub) mj_step(models[worker].get(), d);
        }
      });
    }
    raw_time += now() - t0;
    raw_steps += steps;
  }
  EnvBenchResult r;
  r.env_steps_per_s = env_steps * n / env_time;
  r.raw_physics_steps_per_s = raw_steps * n * decimation / raw_time;
  r.decimation = decimation;
  r.threads = threads;
  r.envs = n;
  return r;
}

}  // namespace ftquad
