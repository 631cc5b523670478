// `ftquad rollout`: one env driven by a scripted controller, every control step written
// to JSON. For looking at the simulation and at failures without any learning.
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/env/vec_env.h"

namespace ftquad::cli {
namespace {

struct RolloutOptions {
  ConfigOptions config;
  double seconds = 5;
  std::string controller = "stand";
  std::vector<std::string> locks, free_swings;
  std::string terrain;
  unsigned long seed = 1;
  std::string out;
};

// Scripted actions: stand holds the default pose; sine moves every joint around it.
void controller_action(const std::string& controller, double t, float* action) {
  for (int j = 0; j < kNumJoints; ++j)
    action[j] = controller == "stand" ? 0.0f : static_cast<float>(0.5 * std::sin(2 * M_PI * 1.5 * t + j * M_PI / 6));
}

nlohmann::json failures_json(const FailureState& state, const RobotSpec& robot) {
  nlohmann::json list = nlohmann::json::array();
  for (int k = 0; k < state.count; ++k) {
    const FailureEvent& e = state.events[k];
    list.push_back({{"joint", robot.joints[e.joint]},
                    {"index", e.joint + 1},
                    {"kind", failure_kind_name(e.kind)},
                    {"time", e.time},
                    {"center", state.active[k] ? nlohmann::json(state.center[k]) : nlohmann::json()},
                    {"tolerance", std::abs(e.tolerance)},
                    {"fired", static_cast<bool>(state.active[k])}});
  }
  return list;
}

void run(const RolloutOptions& o) {
  Config cfg = o.config.load();
  if (!o.terrain.empty()) cfg.set("terrain.types", YAML::Node(std::vector<std::string>{o.terrain}));
  EnvSpec spec = EnvSpec::from_config(cfg);
  if (!o.locks.empty() || !o.free_swings.empty()) {
    spec.failure.schedule.clear();
    for (const auto& l : o.locks)
      spec.failure.schedule.push_back(parse_failure_event("--lock", l, FailureKind::kLock, spec.robot));
    for (const auto& f : o.free_swings)
      spec.failure.schedule.push_back(parse_failure_event("--free-swing", f, FailureKind::kFreeSwing, spec.robot));
  }
  if (!(o.seconds > 0)) throw InputError("--seconds must be positive");
  spec.task.episode_length_s = std::max(spec.task.episode_length_s, o.seconds);

  VecEnv env(spec, 1, 1, o.seed);
  const RobotIndex& r = env.scene().robot();
  const int steps = static_cast<int>(std::lround(o.seconds / spec.task.control_dt()));
  nlohmann::json records = nlohmann::json::array();
  std::string ended = "none";
  FailureState failures = env.failures(0);
  float action[kNumJoints];
  for (int s = 0; s < steps; ++s) {
    const double t = env.episode_time(0);
    controller_action(o.controller, t, action);
    env.step(action);
    if (env.done()[0]) {
      ended = env.timeout()[0] ? "timeout" : "fell";
      failures = env.episode_failures(0);
      break;
    }
    failures = env.failures(0);
    const mjData* d = env.data(0);
    std::vector<double> q(kNumJoints), tau(env.torques(), env.torques() + kNumJoints);
    r.joint_positions(d, q.data());
    const mjtNum* base = d->qpos + r.root_qpos;
    nlohmann::json terms;
    for (int k = 0; k < kNumRewardTerms; ++k) terms[reward_term_names()[k]] = env.reward_terms()[k];
    records.push_back({{"t", env.episode_time(0)},
                       {"reward", env.reward()[0]},
                       {"reward_terms", terms},
                       {"q", q},
                       {"tau", tau},
                       {"flag", failures.flag},
                       {"contacts", env.contacts(0)},
                       {"base_height", base[2] - env.terrain().height(base[0], base[1])}});
  }
  nlohmann::json out = {{"controller", o.controller},
                        {"seconds", o.seconds},
                        {"seed", o.seed},
                        {"control_dt", spec.task.control_dt()},
                        {"terrain", tile_type_name(spec.terrain.types[env.tile(0)[1]])},
                        {"joints", spec.robot.joints},
                        {"ended", ended},
                        {"failures", failures_json(failures, spec.robot)},
                        {"steps", records}};
  write_file_atomic(o.out, out.dump(1) + "\n");
  std::cout << "rollout: " << records.size() << " control steps, ended: " << ended << ", written to " << o.out << "\n";
}

}  // namespace

void add_rollout(CLI::App& app) {
  auto o = std::make_shared<RolloutOptions>();
  CLI::App* cmd = app.add_subcommand("rollout", "run one env with a scripted controller and write every step to JSON");
  o->config.add_to(cmd, "configs/defaults.yaml");
  cmd->add_option("--seconds", o->seconds, "simulated seconds")->required();
  cmd->add_option("--controller", o->controller, "stand | sine")->check(CLI::IsMember({"stand", "sine"}));
  cmd->add_option("--lock", o->locks, "lock JOINT at TIME s with tolerance TOL rad (default 0): JOINT@TIME[:TOL]");
  cmd->add_option("--free-swing", o->free_swings, "free-swinging JOINT from TIME s: JOINT@TIME");
  cmd->add_option("--terrain", o->terrain, "terrain type")->check(CLI::IsMember(tile_type_names()));
  cmd->add_option("--seed", o->seed, "seed");
  cmd->add_option("--out", o->out, "output JSON file")->required();
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
