// `ftquad bench learn`: where a training iteration's time goes, each part against what it
// could be: env steps, batched acting, PPO minibatch updates against plain LibTorch
// forward + backward + Adam of the same networks, and the whole iteration against the sum.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/rl/trainer.h"

namespace ftquad::cli {
namespace {

namespace fs = std::filesystem;

struct BenchLearnOptions {
  ConfigOptions config;
  int iterations = 4, envs = -1, threads = -1;
  bool json = false;
};

// Samples/s of forward + backward + Adam through every network the update trains, on
// random inputs of the update's minibatch shapes, with no PPO around it.
double raw_update_rate(rl::Agent agent, int64_t minibatch, int repeats) {
  const auto& s = agent->spec();
  torch::optim::Adam opt(agent->parameters(), torch::optim::AdamOptions(1e-4));
  const auto obs = torch::randn({minibatch, s.obs_dim}), priv = torch::randn({minibatch, s.privileged_dim});
  const auto history = torch::randn({minibatch, s.history, s.obs_dim});
  auto step = [&] {
    const auto z = agent->z(priv), z_hat = agent->z_hat(history);
    const auto loss = agent->action_mean(obs, z).square().mean() + agent->value(obs, priv).square().mean() +
                      (z - z_hat).square().mean();
    opt.zero_grad();
    loss.backward();
    opt.step();
  };
  step();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) step();
  return minibatch * repeats / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(const BenchLearnOptions& o) {
  Config cfg = o.config.load("train/failure_jt_cnn.yaml");
  if (o.envs > 0) cfg.set("train.envs", YAML::Node(o.envs));
  if (o.threads >= 0) cfg.set("train.threads", YAML::Node(o.threads));
  if (o.iterations < 1) throw InputError("--iterations must be at least 1");
  cfg.set("train.progress", YAML::Node("off"));
  cfg.set("train.frames", YAML::Node(1e12));
  const fs::path dir = fs::temp_directory_path() / ("ftquad-bench-learn-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  double env_s = 0, act_s = 0, update_s = 0, wall = 0, frames = 0, samples = 0;
  int64_t minibatch = 0;
  nlohmann::json j;
  {
    rl::Trainer trainer(cfg, dir.string(), false);
    trainer.iterate();  // warm-up: first allocations, normaliser start
    for (int k = 0; k < o.iterations; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      trainer.iterate();
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto& s = trainer.last();
      env_s += s.env_s;
      act_s += s.act_s;
      update_s += s.update_s;
      samples += static_cast<double>(s.update.samples);
    }
    const auto ppo = rl::PpoSpec::from_config(cfg);
    frames = static_cast<double>(o.iterations) * ppo.steps_per_env * trainer.spec().envs;
    minibatch = ppo.steps_per_env * trainer.spec().envs / ppo.minibatches;
    const double env_rate = frames / env_s, act_rate = frames / act_s, update_rate = samples / update_s;
    const double raw = raw_update_rate(trainer.agent(), minibatch, 2 * ppo.minibatches);
    j = {{"config", o.config.file.empty() ? "configs/train/failure_jt_cnn.yaml" : o.config.file},
         {"envs", trainer.spec().envs},
         {"threads", trainer.spec().threads},
         {"iterations", o.iterations},
         {"networks", trainer.agent()->spec().describe()},
         {"minibatch", minibatch},
         {"epochs", ppo.epochs},
         {"env_steps_per_s", env_rate},
         {"act_samples_per_s", act_rate},
         {"update_samples_per_s", update_rate},
         {"raw_update_samples_per_s", raw},
         {"update_ratio", update_rate / raw},
         {"train_fps", frames / wall},
         {"expected_fps", 1.0 / (1.0 / env_rate + 1.0 / act_rate + ppo.epochs / update_rate)}};
    j["train_ratio"] = j["train_fps"].get<double>() / j["expected_fps"].get<double>();
  }
  fs::remove_all(dir);
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& [k, v] : j.items()) std::cout << k << ": " << v << "\n";
  }
}

}  // namespace

void add_bench_learn(CLI::App* bench) {
  auto o = std::make_shared<BenchLearnOptions>();
  CLI::App* cmd = bench->add_subcommand("learn", "a training iteration's parts against their bare costs");
  o->config.add_to(cmd, "configs/train/failure_jt_cnn.yaml");
  cmd->add_option("--iterations", o->iterations, "timed training iterations (after one warm-up)");
  cmd->add_option("--envs", o->envs, "parallel envs (default: the config's)");
  cmd->add_option("--threads", o->threads, "threads (0: every core; default: the config's)");
  cmd->add_flag("--json", o->json, "print JSON");
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
