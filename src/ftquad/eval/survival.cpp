#include "ftquad/eval/survival.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"
#include "ftquad/eval/stats.h"
#include "ftquad/eval/svg.h"

namespace ftquad::eval {

void SurvivalRule::check() const {
  if (!(after > 0)) throw InputError("--after must be positive");
  if (!(stall_window > 0 && stall_window <= after))
    throw InputError("--stall-window must be positive and at most --after (" + fmt(after) + " s), got " +
                     fmt(stall_window));
  if (!(stall_speed >= 0)) throw InputError("--stall-speed must not be negative, got " + fmt(stall_speed));
}

double stall_start(const std::vector<float>& velocity, double dt, double judged_s, const SurvivalRule& rule) {
  const size_t n = std::max<size_t>(1, static_cast<size_t>(std::lround(rule.stall_window / dt)));
  const size_t judged = std::min(velocity.size(), static_cast<size_t>(std::max(0.0, std::floor(judged_s / dt + 1e-9))));
  double sum = 0;
  for (size_t k = 0; k < judged; ++k) {
    sum += velocity[k] - (k >= n ? velocity[k - n] : 0.0f);
    if (k + 1 >= n && sum / static_cast<double>(n) < rule.stall_speed) return static_cast<double>(k + 1 - n) * dt;
  }
  return -1;
}

Clocks survival_clocks(const EpisodeRecord& e, double dt, const SurvivalRule& rule) {
  const double S = rule.after, t_f = e.sums.failure_time;
  // A fall after the robot left its tile happened on another level: not judged.
  const bool cut = e.left_tile_time >= 0;
  const bool fell = e.fall_time >= 0 && (!cut || e.fall_time <= e.left_tile_time);
  Clocks c;
  c.survival = survival_percent(t_f, fell ? e.fall_time : -1, S);
  const double judged = std::min({S, cut ? e.left_tile_time - t_f : S, fell ? e.fall_time - t_f : S});
  const double stall = stall_start(e.velocity_trace, dt, judged, rule);
  c.walking = stall >= 0 ? 100.0 * stall / S : c.survival;
  c.still_walking = stall < 0 && c.walking >= 100.0;
  return c;
}

nlohmann::json survival_summary(const std::vector<EpisodeRecord>& records, double dt, const SurvivalRule& rule,
                                bool per_robot) {
  std::vector<double> survival, walking, before, after, drift, distance;
  int fell_before = 0, left_tile = 0, still_walking = 0;
  nlohmann::json robots = {{"survival", nlohmann::json::array()},         {"walking", nlohmann::json::array()},
                           {"velocity_after", nlohmann::json::array()},   {"distance_after_m", nlohmann::json::array()},
                           {"level_at_failure", nlohmann::json::array()}, {"level_at_end", nlohmann::json::array()}};
  for (const auto& e : records) {
    const Clocks c = survival_clocks(e, dt, rule);
    survival.push_back(c.survival);
    walking.push_back(c.walking);
    still_walking += c.still_walking;
    double covered = 0;
    for (float v : e.velocity_trace) covered += v * dt;
    distance.push_back(covered);
    // Fell by the failure: no control step began after it (a fall before it, or in its own
    // step), the robots whose velocity_after is null below.
    if (e.fall_time >= 0 && e.sums.steps_after == 0) ++fell_before;
    left_tile += e.left_tile_time >= 0;
    if (e.sums.steps_before) before.push_back(e.sums.velocity_before());
    if (e.sums.steps_after) {
      after.push_back(e.sums.velocity_after());
      drift.push_back(e.heading_drift_deg);
    }
    if (!per_robot) continue;
    robots["survival"].push_back(c.survival);
    robots["walking"].push_back(c.walking);
    robots["velocity_after"].push_back(e.sums.steps_after ? nlohmann::json(e.sums.velocity_after()) : nlohmann::json());
    robots["distance_after_m"].push_back(covered);
    robots["level_at_failure"].push_back(e.level_at_failure);
    robots["level_at_end"].push_back(e.level_at_end);
  }
  auto quantiles = [](const std::vector<double>& v) {
    std::vector<double> q;
    for (int p = 0; p <= 100; ++p) q.push_back(percentile(v, p));
    return q;
  };
  nlohmann::json j = {
      {"instances", records.size()},
      {"velocity_before", mean(before)},
      {"velocity_after", mean(after)},
      {"survival_avg", mean(survival)},
      {"survival_p25", percentile(survival, 25)},
      {"survival_p50", percentile(survival, 50)},
      {"walking_avg", mean(walking)},
      {"walking_p25", percentile(walking, 25)},
      {"walking_p50", percentile(walking, 50)},
      {"distance_after_m", mean(distance)},
      {"still_walking_fraction", records.empty() ? 0.0 : still_walking / static_cast<double>(records.size())},
      {"fell_before_failure", fell_before},
      {"left_tile", left_tile},
      {"heading_drift_deg", mean(drift)},
      {"survival_quantiles", quantiles(survival)},
      {"walking_quantiles", quantiles(walking)}};
  if (per_robot) j["per_robot"] = robots;
  return j;
}

}  // namespace ftquad::eval
