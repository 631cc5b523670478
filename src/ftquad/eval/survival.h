#pragma once
// Survival after a failure, two clocks, both from the failure and as % of the window S:
//   survival (the paper's): stops at a fall;
//   walking: stops at a fall or where the robot stalls, i.e. at the start of the first full
//            trailing window (stall_window s, all after the failure) whose mean forward
//            velocity is below stall_speed. A robot is not judged stalled before one full
//            window has passed since its failure (docs/evaluation.md argues both choices).
// Both clocks judge a robot on the tile (terrain level) it is on at its failure: when it
// walks off that tile standing, its window ends there and counts as survived and walking
// to S, since only a robot that walks on leaves its tile.
#include <nlohmann/json.hpp>

#include <vector>

#include "ftquad/eval/episode_record.h"

namespace ftquad::eval {

struct SurvivalRule {
  double after = 20;         // S, s
  double stall_window = 2;   // s
  double stall_speed = 0.1;  // m/s
  // Throws InputError naming the option (--after, --stall-window, --stall-speed) that is wrong.
  void check() const;
};

// Seconds after the failure at which the robot began to stall (-1: it did not), judging
// only windows that end within the first `judged_s` seconds; `velocity` holds one forward
// velocity per control step of `dt` seconds from the failure.
double stall_start(const std::vector<float>& velocity, double dt, double judged_s, const SurvivalRule& rule);

struct Clocks {
  double survival = 0, walking = 0;  // % of S
  bool still_walking = false;        // neither fallen nor stalled at S (or when it left its tile)
};
Clocks survival_clocks(const EpisodeRecord& e, double dt, const SurvivalRule& rule);

// The survival figures of a set of episodes: instances, velocity_before, velocity_after,
// survival_avg/p25/p50, walking_avg/p25/p50, distance_after_m (mean forward distance from
// the failure to the fall or S), still_walking_fraction, fell_before_failure, left_tile,
// heading_drift_deg, survival_quantiles and walking_quantiles (percentiles 0..100), and
// with `per_robot` each robot's figures and levels (for confidence intervals and the
// per-level table).
nlohmann::json survival_summary(const std::vector<EpisodeRecord>& records, double dt, const SurvivalRule& rule,
                                bool per_robot = false);

}  // namespace ftquad::eval
