// Google Benchmark: phi's share of a PPO minibatch update (forward_windows, backward of the
// adaptation loss) at the presets' sizes, CNN and TCN, on uninterrupted rollouts: what the
// student's update costs beyond the teacher's (`ftquad bench learn`). Counter: samples/s.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "ftquad/env/env_config.h"
#include "ftquad/rl/modules/networks.h"

namespace ftquad {
namespace {

void BM_AdaptorUpdate(benchmark::State& state) {
  Config cfg = Config::load(Config::config_dir() + "/train/failure_jt_cnn.yaml");
  cfg.set(std::string("networks.adaptor.kind=") + (state.range(0) == 0 ? "cnn" : "tcn"));
  torch::set_num_threads(static_cast<int>(state.range(1)));
  const rl::NetSpec spec = rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg));
  const auto phi = rl::make_adaptor(spec);
  // A minibatch by env: 32 envs of a 128-env, 24-step rollout, each one run of windows.
  const int64_t envs = 32, steps = 24, rows_per_env = spec.history + steps - 1;
  torch::manual_seed(1);
  const auto rows = torch::randn({envs * rows_per_env, spec.obs_dim});
  const auto starts =
      (torch::arange(envs, torch::kLong).unsqueeze(1) * rows_per_env + torch::arange(steps, torch::kLong)).flatten();
  const auto z = torch::randn({envs * steps, spec.latent});
  for (auto _ : state) {
    phi->zero_grad();
    (phi->forward_windows(rows, starts) - z).square().sum(-1).mean().backward();
  }
  state.SetLabel(state.range(0) == 0 ? "cnn" : "tcn");
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(envs * steps), benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK(BM_AdaptorUpdate)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace ftquad

BENCHMARK_MAIN();
