#include "ftquad/rl/runner/curriculum.h"

#include <algorithm>
#include <numeric>

#include "ftquad/common/error.h"

namespace ftquad::rl {

CurriculumSpec CurriculumSpec::from_config(const Config& cfg) {
  CurriculumSpec s;
  cfg.read("train.curriculum", {{"enabled", s.enabled},
                                {"promote_distance", s.promote_distance},
                                {"demote_fraction", s.demote_fraction},
                                {"max_init_level", s.max_init_level}});
  if (s.promote_distance <= 0 || s.demote_fraction < 0 || s.max_init_level < 0)
    throw InputError("'train.curriculum' needs promote_distance > 0, demote_fraction >= 0 and max_init_level >= 0");
  return s;
}

TerrainCurriculum::TerrainCurriculum(const CurriculumSpec& spec, VecEnv& env, unsigned long seed,
                                     const std::vector<int>& levels)
    : spec_(spec),
      env_(env),
      demote_distance_(spec.demote_fraction * env.spec().reward.target_velocity * env.spec().task.episode_length_s),
      rng_(seed, 0x7e77a1ull),
      levels_(env.num_envs(), 0) {
  if (!spec_.enabled) return;
  const int top = env.terrain().levels() - 1;
  const bool restore = static_cast<int>(levels.size()) == env.num_envs();  // else (another env count): drawn afresh
  for (int i = 0; i < env.num_envs(); ++i) {
    levels_[i] = restore ? std::clamp(levels[i], 0, top) : rng_.integer(0, std::min(spec_.max_init_level, top));
    env.set_tile(i, levels_[i], -1);
  }
  env.reset();
}

int TerrainCurriculum::next_level(int level, double distance) {
  const int levels = env_.terrain().levels();
  if (distance > spec_.promote_distance) return level + 1 < levels ? level + 1 : rng_.integer(0, levels - 1);
  if (distance < demote_distance_) return std::max(level - 1, 0);
  return level;
}

void TerrainCurriculum::update() {
  if (!spec_.enabled) return;
  const double dt = env_.spec().task.control_dt();
  for (int i = 0; i < env_.num_envs(); ++i) {
    if (!env_.done()[i]) continue;
    levels_[i] = next_level(levels_[i], env_.episode_forward_velocity()[i] * env_.episode_length()[i] * dt);
    env_.set_tile(i, levels_[i], -1);
  }
}

double TerrainCurriculum::mean_level() const {
  return std::accumulate(levels_.begin(), levels_.end(), 0.0) / static_cast<double>(levels_.size());
}

}  // namespace ftquad::rl
