// `ftquad eval`: a trained policy's return, forward velocity and survival.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/common/thread_pool.h"
#include "ftquad/rl/evaluate.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad::cli {
namespace {

struct EvalCliOptions {
  ConfigOptions config;
  std::string checkpoint, terrain, failures, out;
  rl::EvalOptions eval;
  int threads = 0;
  bool teacher = false;
};

void run(const EvalCliOptions& o) {
  rl::LoadedPolicy policy = rl::load_policy(o.checkpoint);
  if (o.teacher) {
    if (!policy.has_teacher) throw InputError("'" + o.checkpoint + "' holds no teacher (a student's policy.pt); pass a training checkpoint");
    policy.student = false;
  }
  // The env the policy was trained in, unless another config is given.
  Config cfg = o.config.file.empty() ? policy.config : o.config.load();
  if (o.config.file.empty())
    for (const auto& s : o.config.sets) cfg.set(s);
  if (!o.terrain.empty()) cfg.set("terrain.types", YAML::Load("[" + o.terrain + "]"));
  if (!o.failures.empty()) cfg.set("failure.enabled", YAML::Node(o.failures == "on"));
  rl::EvalOptions e = o.eval;
  e.threads = resolve_threads(o.threads);
  torch::set_num_threads(e.threads);
  const rl::EvalResult r = rl::evaluate(policy, cfg, e);
  const nlohmann::json j = {{"checkpoint", o.checkpoint},
                            {"policy", policy.student ? "student" : "teacher"},
                            {"terrain", cfg.strs("terrain.types")},
                            {"failures", cfg.boolean("failure.enabled")},
                            {"episodes", r.episodes},
                            {"seconds", r.seconds},
                            {"seed", e.seed},
                            {"mean_return", r.mean_return},
                            {"forward_velocity", r.forward_velocity},
                            {"survival", r.survival},
                            {"episode_length_s", r.episode_length_s}};
  write_file_atomic(o.out, j.dump(2) + "\n");
  std::cout << j.dump(2) << "\n";
}

}  // namespace

void add_eval(CLI::App& app) {
  auto o = std::make_shared<EvalCliOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "evaluate a trained policy (deterministic actions)");
  o->config.add_to(cmd, "the config stored in the checkpoint");
  cmd->add_option("--checkpoint", o->checkpoint, "training checkpoint or policy.pt")->required();
  cmd->add_option("--episodes", o->eval.episodes, "episodes (one per env, run together)");
  cmd->add_option("--seconds", o->eval.seconds, "length of each episode, s");
  cmd->add_option("--terrain", o->terrain, "terrain type")->check(CLI::IsMember(tile_type_names()));
  cmd->add_option("--failures", o->failures, "joint failures on or off (default: as trained)")->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--seed", o->eval.seed, "random seed");
  cmd->add_option("--threads", o->threads, "threads (0: every core)");
  cmd->add_flag("--teacher", o->teacher, "run the teacher (mu + pi on privileged information) of a training checkpoint");
  cmd->add_option("--json", o->out, "output JSON file")->required();
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
