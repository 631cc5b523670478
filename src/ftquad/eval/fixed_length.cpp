#include "ftquad/eval/fixed_length.h"

#include <vector>

#include "ftquad/common/error.h"

namespace ftquad::eval {

nlohmann::json run_fixed_length(const EvaluatedAgent& agent, const std::string& checkpoint, Config cfg,
                                const FixedLengthOptions& o) {
  if (!o.terrain.empty()) cfg.set("terrain.types", YAML::Node(std::vector<std::string>{o.terrain}));
  if (!o.failures.empty()) cfg.set("failure.enabled", YAML::Node(o.failures == "on"));
  if (o.run.episodes < 1) throw InputError("--episodes must be at least 1");
  if (!(o.run.seconds > 0)) throw InputError("--seconds must be positive");
  const EpisodeTotals r = run_fixed_episodes(agent.act, EnvSpec::from_config(cfg), o.run);
  return {{"checkpoint", checkpoint},
          {"policy", agent.student ? "student" : "teacher"},
          {"terrain", cfg.strs("terrain.types")},
          {"failures", cfg.boolean("failure.enabled")},
          {"episodes", o.run.episodes},
          {"seconds", o.run.seconds},
          {"seed", o.run.seed},
          {"mean_return", r.mean_return},
          {"forward_velocity", r.forward_velocity},
          {"survival", r.survival},
          {"episode_length_s", r.episode_length_s},
          {"mujoco", mujoco_version()},
          {"trained_mujoco", agent.trained_mujoco}};
}

}  // namespace ftquad::eval
