// The batched episode runner and the sums every measurement starts from (env/episodes.h).
#include <gtest/gtest.h>

#include <cmath>

#include "ftquad/env/episodes.h"
#include "helpers.h"

namespace ftquad {
namespace {

// The default pose as the action of every env: the robot stands.
void stand(const VecEnv& env, float* actions) {
  std::fill(actions, actions + static_cast<size_t>(env.num_envs()) * env.action_dim(), 0.0f);
}

// Three episodes in one batch: a lock due at 0.5 s in a 1 s episode, a lock due after its
// 0.4 s end, and none. Each episode's sums split its steps at the failure, and its return
// and velocities are those of the steps an observer saw while the episode ran.
TEST(EpisodeSums, SplitEachEpisodeAtItsFailureAndSumWhatItsStepsShowed) {
  const EnvSpec spec = test::spec_with({"randomization.enabled=false"});
  const double dt = spec.task.control_dt();
  std::vector<EpisodeSetup> setups(3);
  setups[0].end_time = 1.0;
  setups[0].failures = {{3, FailureKind::kLock, 0.5, 0.0}};
  setups[1].end_time = 0.4;
  setups[1].failures = {{3, FailureKind::kLock, 1.0, 0.0}};
  setups[2].end_time = 0.6;
  std::vector<double> seen_ret(3), seen_v_before(3), seen_v_after(3);
  const StepObserver observe = [&](const VecEnv& env, double t) {
    for (int i = 0; i < 3; ++i) {
      if (t > setups[i].end_time + 1e-9) continue;
      seen_ret[i] += env.reward()[i];
      const bool after = i == 0 && t > 0.5 + 1e-9;  // the step that begins at the lock is after it
      (after ? seen_v_after : seen_v_before)[i] += env.forward_velocity()[i];
    }
  };
  SumsWatcher watcher(3);
  run_episodes(stand, spec, setups, 1, 5, watcher, nullptr, observe);
  const auto& s = watcher.sums();
  EXPECT_EQ(s[0].failure_time, 0.5);
  EXPECT_EQ(s[0].steps_before, std::lround(0.5 / dt));
  EXPECT_EQ(s[0].steps_after, std::lround(0.5 / dt));
  EXPECT_EQ(s[1].failure_time, 1.0);  // due, never reached
  EXPECT_EQ(s[1].steps_before, std::lround(0.4 / dt));
  EXPECT_EQ(s[1].steps_after, 0);
  EXPECT_EQ(s[2].failure_time, -1);
  EXPECT_EQ(s[2].steps_before, std::lround(0.6 / dt));
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(s[i].fell) << i;
    EXPECT_DOUBLE_EQ(s[i].ret, seen_ret[i]) << i;
    EXPECT_DOUBLE_EQ(s[i].velocity_before(), seen_v_before[i] / s[i].steps_before) << i;
    EXPECT_DOUBLE_EQ(s[i].velocity_after(), s[i].steps_after ? seen_v_after[i] / s[i].steps_after : 0) << i;
  }
}

}  // namespace
}  // namespace ftquad
