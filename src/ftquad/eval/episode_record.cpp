#include "ftquad/eval/episode_record.h"

#include <array>
#include <cmath>

#include "ftquad/env/layout.h"
#include "ftquad/env/observation.h"

namespace ftquad::eval {

namespace {

double heading(const VecEnv& env, int i) {
  return yaw_of(env.data(i)->qpos + env.scene().robot().root_qpos + 3);  // w, x, y, z
}

// The (level, column) of the tile (or lane) under env i's base; -1 each off the tiles.
std::array<int, 2> tile_under(const VecEnv& env, int i) {
  const mjtNum* p = env.data(i)->qpos + env.scene().robot().root_qpos;
  return env.terrain().tile_at(p[0], p[1]);
}

double wrapped_degrees(double radians) { return std::abs(std::remainder(radians, 2 * M_PI)) * 180.0 / M_PI; }

class Recorder : public SumsWatcher {
 public:
  explicit Recorder(size_t episodes) : SumsWatcher(episodes), records_(episodes), seen_(episodes) {}

  void start(const VecEnv& env, int i, size_t e) override {
    SumsWatcher::start(env, i, e);
    seen_[e].yaw_last = heading(env, i);
    if (!env.spec().task.commands.enabled) return;
    // Tracking: measured against the privileged input's base velocities (body frame).
    for (const Slice& s : privileged_layout(env.spec().terrain.num_points(), env.spec().task.commands)) {
      if (s.name == "base_linear_velocity") linear_at_ = s.offset;
      if (s.name == "base_angular_velocity") angular_at_ = s.offset;
    }
    seen_[e].asked = env.command(i);
  }

  void step(const VecEnv& env, int i, size_t e, double t, bool fell, bool ends) override {
    const bool after = add(env, i, e, t, fell);
    const EpisodeSums& sums = sums_[e];
    EpisodeRecord& r = records_[e];
    Seen& s = seen_[e];
    if (after) r.velocity_trace.push_back(env.forward_velocity()[i]);
    if (!fell) {  // after a fall the env has already reset
      s.yaw_last = heading(env, i);
      if (env.spec().task.commands.enabled) track(env, i, r, s, after);
      const auto tile = tile_under(env, i);
      r.level_at_end = tile[0];
      if (s.failed && r.left_tile_time < 0 && tile != s.tile_at_failure) r.left_tile_time = t;
    }
    if (sums.failure_time >= 0 && !s.failed && t >= sums.failure_time - 1e-9) {
      s.failed = true;
      s.yaw_at_failure = s.yaw_last;
      s.tile_at_failure = fell ? std::array<int, 2>{-1, -1} : tile_under(env, i);
      r.level_at_failure = s.tile_at_failure[0];
    }
    if (fell) r.fall_time = t;
    if (!ends) {
      if (env.spec().task.commands.enabled) s.asked = env.command(i);  // what the next step is asked
      return;
    }
    if (s.failed) r.heading_drift_deg = wrapped_degrees(s.yaw_last - s.yaw_at_failure);
    r.sums = sums;
    for (int k = 0; k < kCommandDim; ++k) {
      if (s.tracked_before) r.error_before[k] /= s.tracked_before;
      if (s.tracked_after) r.error_after[k] /= s.tracked_after;
    }
  }

  std::vector<EpisodeRecord>& records() { return records_; }

 private:
  struct Seen;
  // Adds this step's |measured - asked| to the record's error before or after the failure
  // (a sum until the episode ends).
  void track(const VecEnv& env, int i, EpisodeRecord& r, Seen& s, bool after) const {
    const float* p = env.privileged() + static_cast<size_t>(i) * env.privileged_dim();
    const Command measured = {p[linear_at_], p[linear_at_ + 1], p[angular_at_ + 2]};
    Command& error = after ? r.error_after : r.error_before;
    for (int k = 0; k < kCommandDim; ++k) error[k] += std::abs(measured[k] - s.asked[k]);
    ++(after ? s.tracked_after : s.tracked_before);
  }
  // What a record is made from while its episode runs.
  struct Seen {
    bool failed = false;  // its first failure has fired
    double yaw_last = 0, yaw_at_failure = 0;
    std::array<int, 2> tile_at_failure{-1, -1};
    Command asked{};  // the command of the step being run (task.commands on)
    int tracked_before = 0, tracked_after = 0;
  };
  int linear_at_ = 0, angular_at_ = 0;  // offsets of the base velocities in the privileged input
  std::vector<EpisodeRecord> records_;
  std::vector<Seen> seen_;
};

}  // namespace

std::vector<EpisodeRecord> record_episodes(const Actor& act, const EnvSpec& spec,
                                           const std::vector<EpisodeSetup>& setups, int threads, unsigned long seed,
                                           EpisodeRunStats* stats, const StepObserver& observe) {
  Recorder recorder(setups.size());
  run_episodes(act, spec, setups, threads, seed, recorder, stats, observe);
  return std::move(recorder.records());
}

}  // namespace ftquad::eval
