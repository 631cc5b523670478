#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "ftquad/common/error.h"
#include "helpers.h"

namespace ftquad {
namespace {

FailureSpec failure_spec(const std::vector<std::string>& sets) {
  const EnvSpec spec = test::spec_with(sets);
  return spec.failure;
}

TEST(FailureFlags, ReadJointTimeAndToleranceAndRefuseWhatIsNotAFailure) {
  const RobotSpec robot = test::spec_with({}).robot;
  const FailureEvent e = parse_failure_event("--lock", "RL_thigh@1.5:-0.2", FailureKind::kLock, robot);
  EXPECT_EQ(robot.joints[e.joint], "RL_thigh");
  EXPECT_EQ(e.time, 1.5);
  EXPECT_EQ(e.tolerance, -0.2);
  // "inf" reads as a number (std::stod), and a lock at t = inf never comes.
  for (const char* bad :
       {"FR_hip@inf", "FR_hip@-1", "FR_hip@nan", "FR_hip@1:inf", "FR_hip@", "@1", "FR_hip@1x", "FR_knee@1", "3@1"})
    EXPECT_THROW(parse_failure_event("--lock", bad, FailureKind::kLock, robot), InputError) << bad;
  EXPECT_THROW(parse_failure_event("--free-swing", "FR_hip@1:0.1", FailureKind::kFreeSwing, robot), InputError);
}

TEST(FailureSampling, FollowsThePapersDistributions) {
  const FailureSpec spec = failure_spec({"failure.enabled=true", "failure.time=[2, 8]", "failure.theta_max=0.2"});
  Rng rng(7);
  FailureState state;
  const int n = 24000;
  std::array<int, kNumJoints> counts{};
  double t_sum = 0, tol_sum = 0, tol_sq = 0, t_min = 1e9, t_max = -1e9;
  for (int k = 0; k < n; ++k) {
    sample_failures(spec, rng, state);
    ASSERT_EQ(state.count, 1);
    const FailureEvent& e = state.events[0];
    EXPECT_EQ(e.kind, FailureKind::kLock);
    ++counts[e.joint];
    t_sum += e.time;
    t_min = std::min(t_min, e.time);
    t_max = std::max(t_max, e.time);
    tol_sum += e.tolerance;
    tol_sq += e.tolerance * e.tolerance;
  }
  // T_f ~ U(2, 8): inside the range, reaching both ends, mean 5 (its s.e. is 0.011).
  EXPECT_GE(t_min, 2.0);
  EXPECT_LT(t_max, 8.0);
  EXPECT_LT(t_min, 2.01);
  EXPECT_GT(t_max, 7.99);
  EXPECT_NEAR(t_sum / n, 5.0, 0.045);
  // J_f ~ U{1..12}: chi-square with 11 degrees of freedom below its 0.1% critical value.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - n / 12.0) * (c - n / 12.0) / (n / 12.0);
  EXPECT_LT(chi2, 31.3);
  // theta_tol ~ N(0, 0.2^2), signed.
  const double mean = tol_sum / n, sd = std::sqrt(tol_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.2, 0.006);
}

TEST(FailureSampling, PlacementAndKinds) {
  Rng rng(3);
  FailureState state;
  const FailureSpec same = failure_spec({"failure.enabled=true", "failure.count=3", "failure.placement=same_leg"});
  const FailureSpec across = failure_spec({"failure.enabled=true", "failure.count=2", "failure.placement=across_legs",
                                           "failure.free_swing_probability=0.3"});
  int free = 0, total = 0;
  for (int k = 0; k < 2000; ++k) {
    sample_failures(same, rng, state);
    ASSERT_EQ(state.count, 3);
    std::set<int> joints, legs;
    for (int e = 0; e < 3; ++e) joints.insert(state.events[e].joint), legs.insert(state.events[e].joint / 3);
    EXPECT_EQ(joints.size(), 3u);
    EXPECT_EQ(legs.size(), 1u);
    EXPECT_DOUBLE_EQ(state.events[0].time, state.events[2].time);

    sample_failures(across, rng, state);
    ASSERT_EQ(state.count, 2);
    EXPECT_NE(state.events[0].joint / 3, state.events[1].joint / 3);
    for (int e = 0; e < 2; ++e, ++total) free += state.events[e].kind == FailureKind::kFreeSwing;
  }
  EXPECT_NEAR(static_cast<double>(free) / total, 0.3, 0.03);
  // BaseEnv draws none.
  sample_failures(failure_spec({}), rng, state);
  EXPECT_EQ(state.count, 0);
}

// A deviation from the paper (which trains on hardlocks only): a share of the sampled locks
// become softlocks, free swings keep their own share.
TEST(FailureSampling, SoftlocksComeAtTheirProbability) {
  const FailureSpec spec =
      failure_spec({"failure.enabled=true", "failure.softlock_probability=0.4", "failure.free_swing_probability=0.2"});
  Rng rng(11);
  FailureState state;
  const int n = 20000;
  std::array<int, 3> kinds{};  // lock, free swing, softlock
  for (int k = 0; k < n; ++k) {
    sample_failures(spec, rng, state);
    ++kinds[static_cast<int>(state.events[0].kind)];
  }
  // Binomial standard errors are below 0.0035; 4 of them.
  EXPECT_NEAR(kinds[static_cast<int>(FailureKind::kFreeSwing)] / static_cast<double>(n), 0.2, 0.014);
  EXPECT_NEAR(kinds[static_cast<int>(FailureKind::kSoftLock)] / static_cast<double>(n), 0.8 * 0.4, 0.014);
  EXPECT_NEAR(kinds[static_cast<int>(FailureKind::kLock)] / static_cast<double>(n), 0.8 * 0.6, 0.014);
  for (const char* bad : {"failure.softlock_probability=1.5", "failure.softlock_probability=-0.1"})
    EXPECT_THROW(failure_spec({bad}), InputError) << bad;
}

// One env, no randomisation, a scheduled failure.
VecEnv scheduled_env(const std::vector<FailureEvent>& schedule, double episode_s = 20) {
  EnvSpec spec = test::spec_with({"randomization.enabled=false", "env.episode_length_s=" + std::to_string(episode_s)});
  spec.failure.schedule = schedule;
  return VecEnv(spec, 1, 1, 5);
}

void sine(double t, float* a) {
  for (int j = 0; j < kNumJoints; ++j) a[j] = static_cast<float>(0.5 * std::sin(2 * M_PI * 1.5 * t + j * M_PI / 6));
}

TEST(FailureEnv, FlagIsZeroBeforeTfThenJfThenZeroAfterReset) {
  VecEnv env = scheduled_env({{2, FailureKind::kLock, 0.5, 0.05}}, 1.0);  // FR_calf: J_f = 3
  const int flag_at = env.privileged_dim() - 1;
  float stand[kNumJoints] = {};
  EXPECT_EQ(env.privileged()[flag_at], 0.0f);
  bool reset_seen = false;
  for (int s = 0; s < 50 && !reset_seen; ++s) {
    const double t = env.episode_time(0);  // time at which this step's failures are checked
    env.step(stand);
    if (env.done()[0]) {
      EXPECT_TRUE(env.timeout()[0]);
      EXPECT_EQ(env.privileged()[flag_at], 0.0f);  // the observation is already the next episode's
      EXPECT_EQ(env.failures(0).flag, 0);
      EXPECT_EQ(env.episode_failures(0).flag, 3);
      reset_seen = true;
    } else {
      EXPECT_EQ(env.privileged()[flag_at], t < 0.5 ? 0.0f : 3.0f) << "t=" << t;
    }
  }
  EXPECT_TRUE(reset_seen);
}

TEST(FailureEnv, LockedJointStaysInItsRangeWhileOthersMove) {
  const double tol = 0.05;
  VecEnv env = scheduled_env({{5, FailureKind::kLock, 1.0, tol}});  // FL_calf
  float a[kNumJoints];
  std::array<double, kNumJoints> lo, hi;
  lo.fill(1e9);
  hi.fill(-1e9);
  double worst = 0;
  for (int s = 0; s < 200; ++s) {
    sine(env.episode_time(0), a);
    env.step(a);
    ASSERT_FALSE(env.done()[0]) << "fell at step " << s;
    if (!env.failures(0).active[0]) continue;
    const auto q = test::joint_angles(env, 0);
    worst = std::max(worst, std::abs(q[5] - env.failures(0).center[0]));
    for (int j = 0; j < kNumJoints; ++j) lo[j] = std::min(lo[j], q[j]), hi[j] = std::max(hi[j], q[j]);
  }
  EXPECT_LT(worst, tol + 0.01);  // MuJoCo's limits are soft; the lock's stiffer solref keeps it close
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == 5) continue;
    EXPECT_GT(hi[j] - lo[j], 0.1) << "joint " << j << " stopped moving";
  }
}

TEST(FailureEnv, FreeSwingingJointGetsZeroTorque) {
  VecEnv env = scheduled_env({{7, FailureKind::kFreeSwing, 0.4, 0.0}});  // RR_thigh
  float a[kNumJoints];
  double before = 0;
  for (int s = 0; s < 60; ++s) {
    sine(env.episode_time(0), a);
    env.step(a);
    const float tau = env.torques()[7];
    if (env.failures(0).active[0]) {
      EXPECT_EQ(tau, 0.0f) << "step " << s;
    } else {
      before = std::max(before, static_cast<double>(std::abs(tau)));
    }
  }
  EXPECT_GT(before, 0.5);  // the motor did work before the failure
  EXPECT_EQ(env.failures(0).flag, 8);
}

}  // namespace
}  // namespace ftquad
