#pragma once
// What the paper's protocols measure of each episode around its failure: the failure and
// fall times, the return, the velocity before and after, the heading drift and the tile and
// level the robot was on. Recorded while env/episodes.h runs the episodes.
#include <vector>

#include "ftquad/env/episodes.h"

namespace ftquad::eval {

struct EpisodeRecord {
  // The failure time, the return, and the alive steps and forward velocity before and from
  // the failure, as every measurement of an episode sums them.
  EpisodeSums sums;
  double fall_time = -1;  // s, -1 while still up at end_time
  // Mean |measured - commanded| of vx, vy (m/s, body frame) and the yaw rate (rad/s) over
  // the alive steps before / from the failure (task.commands on; zeros otherwise).
  Command error_before{}, error_after{};
  double heading_drift_deg = 0;  // |heading change| from the failure to the fall or the end
  // Forward velocity (m/s) of every alive step from the failure on, for the stall clock.
  std::vector<float> velocity_trace;
  // Terrain level of the tile under the base (-1: off the tiles) at the failure and at the
  // last alive step; when the base first left the tile it was on at the failure (-1: never).
  int level_at_failure = -1, level_at_end = -1;
  double left_tile_time = -1;
};

// run_episodes with `act`, recording every episode.
std::vector<EpisodeRecord> record_episodes(const Actor& act, const EnvSpec& spec,
                                           const std::vector<EpisodeSetup>& setups, int threads, unsigned long seed,
                                           EpisodeRunStats* stats = nullptr, const StepObserver& observe = {});

}  // namespace ftquad::eval
