#pragma once
// Terrain curriculum (legged_gym's): every env starts on a random level of its terrain
// column, from 0 up to `max_init_level`; after each episode it moves one level up if it
// walked farther than `promote_distance`, one level down if it walked less than
// `demote_fraction` of what the target velocity would cover in a full episode, and an env
// that passes the top level goes to a random level. The new level applies from the env's
// next reset (the episode that just began keeps its tile). A resumed run continues from
// the levels its checkpoint holds.
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/common/rng.h"
#include "ftquad/env/vec_env.h"

namespace ftquad::rl {

struct CurriculumSpec {
  bool enabled{};
  double promote_distance{};  // m
  double demote_fraction{};
  int max_init_level{};  // first levels are drawn from 0..this (clamped to the top level)
  static CurriculumSpec from_config(const Config& cfg);
};

class TerrainCurriculum {
 public:
  // Draws every env's first level, or takes `levels` (from a checkpoint, when it holds one
  // per env), and resets the env (when enabled). `seed` seeds the level draws.
  TerrainCurriculum(const CurriculumSpec& spec, VecEnv& env, unsigned long seed, const std::vector<int>& levels = {});
  // After env.step(): moves the envs whose episode ended.
  void update();
  double mean_level() const;                                  // mean level over envs (0 = easiest)
  const std::vector<int>& levels() const { return levels_; }  // each env's level for its next reset
  // The level after an episode that covered `distance` metres on `level`.
  int next_level(int level, double distance);

 private:
  CurriculumSpec spec_;
  VecEnv& env_;
  double demote_distance_;
  Rng rng_;
  std::vector<int> levels_;
};

}  // namespace ftquad::rl
