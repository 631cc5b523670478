// `ftquad bench env`: the vectorised env's throughput as a ratio to bare mj_step.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/env/physics_bench.h"

namespace ftquad::cli {
namespace {

struct BenchEnvOptions {
  ConfigOptions config;
  int envs = 256, threads = 2;
  double seconds = 6;
  std::vector<std::string> terrains = {"flat"};
  bool json = false;
};

void run(const BenchEnvOptions& o) {
  Config cfg = o.config.load("env/failure.yaml");
  cfg.set("terrain.types", YAML::Node(o.terrains));
  if (!(o.seconds > 0)) throw InputError("--seconds must be positive");
  VecEnv env(EnvSpec::from_config(cfg), o.envs, o.threads, 1);
  const EnvBenchResult r = bench_env(env, o.threads, o.seconds, 1);
  nlohmann::json breakdown = nlohmann::json::object();
  for (const auto& b : r.breakdown)
    breakdown[b.terrain] = {{"physics_steps", b.steps},
                            {"us_per_step", b.us_per_step},
                            {"contacts_per_step", b.contacts},
                            {"contacts_per_step_by_pair", b.contacts_by_pair},
                            {"constraints_per_step", b.constraints},
                            {"solver_iterations_per_step", b.solver_iterations}};
  const nlohmann::json j = {{"env_steps_per_s", r.env_steps_per_s},
                            {"physics_breakdown", breakdown},
                            {"raw_physics_steps_per_s", r.raw_physics_steps_per_s},
                            {"decimation", r.decimation},
                            {"ratio", r.ratio()},
                            {"threads", r.threads},
                            {"envs", r.envs},
                            {"terrain", o.terrains},
                            {"mujoco", mujoco_version()}};
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "env " << r.env_steps_per_s << " control steps/s, raw " << r.raw_physics_steps_per_s
              << " physics steps/s, ratio " << r.ratio() << " (" << r.threads << " threads, " << r.envs << " envs, "
              << j["terrain"].dump() << ")\n";
  }
}

}  // namespace

void add_bench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "throughput benchmarks");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchEnvOptions>();
  CLI::App* cmd = bench->add_subcommand("env", "vectorised env steps/s against bare mj_step on the same model");
  o->config.add_to(cmd, "configs/env/failure.yaml");
  cmd->add_option("--envs", o->envs, "number of envs");
  cmd->add_option("--threads", o->threads, "worker threads");
  cmd->add_option("--seconds", o->seconds, "wall time to measure, both sides together");
  cmd->add_option("--terrain", o->terrains, "terrain types, comma-separated (envs spread over them)")
      ->delimiter(',')
      ->check(CLI::IsMember(tile_type_names()));
  cmd->add_flag("--json", o->json, "print JSON");
  cmd->callback([o] { run(*o); });
  add_bench_learn(bench);
  add_bench_infer(bench);
}

}  // namespace ftquad::cli
