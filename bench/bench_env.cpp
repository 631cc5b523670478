// Google Benchmark: the vectorised env against bare mj_step on the same model, by the same
// torque-replay method as `ftquad bench env` (physics_bench.h). The counters are the
// figures; a row's time is only the length of the measurement.
#include <benchmark/benchmark.h>

#include "ftquad/env/physics_bench.h"

namespace ftquad {
namespace {

void BM_EnvVsBarePhysics(benchmark::State& state) {
  const char* terrain = state.range(0) == 0 ? "flat" : "rough_slope";
  const int threads = static_cast<int>(state.range(1));
  Config cfg = Config::load(Config::config_dir() + "/env/failure.yaml");
  cfg.set(std::string("terrain.types=[") + terrain + "]");
  VecEnv env(EnvSpec::from_config(cfg), 128, threads, 1);
  EnvBenchResult r;
  for (auto _ : state) r = bench_env(env, threads, 3.0, 1);
  state.SetLabel(terrain);
  state.counters["env_steps_per_s"] = r.env_steps_per_s;
  state.counters["raw_physics_steps_per_s"] = r.raw_physics_steps_per_s;
  state.counters["ratio"] = r.ratio();
}

BENCHMARK(BM_EnvVsBarePhysics)->ArgsProduct({{0, 1}, {1, 2}})->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace ftquad

BENCHMARK_MAIN();
