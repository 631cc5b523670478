#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include <mujoco/mujoco.h>

#include "ftquad/env/layout.h"
#include "ftquad/env/observation.h"
#include "helpers.h"

namespace ftquad {
namespace {

std::vector<float> random_actions(int n, int steps, unsigned long seed) {
  Rng rng(seed);
  std::vector<float> a(static_cast<size_t>(n) * steps * kNumJoints);
  for (auto& x : a) x = static_cast<float>(rng.uniform(-1, 1));
  return a;
}

TEST(VecEnv, DimensionsAreThePapers) {
  VecEnv env(test::spec_with({}), 2, 1, 1);
  EXPECT_EQ(env.obs_dim(), 42);
  EXPECT_EQ(env.history().length, 50);
  EXPECT_EQ(env.history().dim, 42);
  EXPECT_EQ(env.privileged_dim(), 163);
  EXPECT_EQ(env.action_dim(), 12);
}

TEST(VecEnv, A1StandsForFiveSecondsOnFlatGround) {
  VecEnv env(test::spec_with({"randomization.enabled=false"}), 1, 1, 1);
  const float stand[kNumJoints] = {};
  double lowest = 1e9;
  for (int s = 0; s < 250; ++s) {
    env.step(stand);
    ASSERT_FALSE(env.done()[0]) << "fell at step " << s;
    lowest = std::min(lowest, env.data(0)->qpos[2]);
  }
  EXPECT_GT(lowest, 0.2);
  for (bool c : env.contacts(0)) EXPECT_TRUE(c);
  for (const Slice& s : privileged_layout(env.spec().terrain.num_points(), env.spec().task.commands)) {
    if (s.name == "base_linear_velocity") {
      EXPECT_LT(std::abs(env.privileged()[s.offset]), 0.05);  // standing still: vx ~ 0
    }
  }
}

TEST(VecEnv, RandomisedValuesStayInTheirRangesAndDiffer) {
  const EnvSpec spec = test::spec_with({});
  VecEnv env(spec, 32, 2, 3);
  const auto& r = spec.randomization;
  std::set<double> frictions;
  for (int i = 0; i < env.num_envs(); ++i) {
    const DomainParams& p = env.params(i);
    EXPECT_GE(p.payload_mass, r.payload_mass.first);
    EXPECT_LE(p.payload_mass, r.payload_mass.second);
    for (double c : p.payload_com) EXPECT_TRUE(c >= r.payload_com.first && c <= r.payload_com.second);
    for (double s : p.motor_strength) EXPECT_TRUE(s >= r.motor_strength.first && s <= r.motor_strength.second);
    EXPECT_TRUE(p.friction >= r.friction.first && p.friction <= r.friction.second);
    EXPECT_TRUE(p.link_mass_scale >= r.link_mass_scale.first && p.link_mass_scale <= r.link_mass_scale.second);
    frictions.insert(p.friction);
    // The privileged d carries the same values.
    const float* d = env.privileged() + static_cast<size_t>(i) * env.privileged_dim();
    EXPECT_FLOAT_EQ(d[0], static_cast<float>(p.payload_mass));
    EXPECT_FLOAT_EQ(d[15], static_cast<float>(p.friction));
  }
  EXPECT_EQ(frictions.size(), 32u);
  // Each env's model values are its own: friction and trunk mass as written for that env.
  ModelPtr m = env.scene().copy_model();
  const int trunk = env.scene().robot().trunk_body;
  for (int i : {0, 1}) {
    env.write_model(i, m.get());
    EXPECT_DOUBLE_EQ(m->geom_friction[0], env.params(i).friction);
    EXPECT_NEAR(m->body_mass[trunk], 4.713 + env.params(i).payload_mass, 1e-9);
  }
}

// Steps a FailureEnv on rough ground with random actions and early failures, returning
// every buffer of env 0..n-1 concatenated over the steps.
std::vector<float> trace(int envs, int threads, int steps, std::vector<std::string> sets = {}) {
  sets.insert(sets.end(), {"failure.time=[0.1, 0.6]", "terrain.types=[rough_slope, discrete]"});
  VecEnv env(test::spec_with(sets, "configs/env/failure.yaml"), envs, threads, 11);
  const auto actions = random_actions(envs, steps, 5);
  std::vector<float> out;
  for (int s = 0; s < steps; ++s) {
    env.step(actions.data() + static_cast<size_t>(s) * envs * kNumJoints);
    out.insert(out.end(), env.obs(), env.obs() + envs * env.obs_dim());
    out.insert(out.end(), env.privileged(), env.privileged() + envs * env.privileged_dim());
    out.insert(out.end(), env.reward(), env.reward() + envs);
    out.insert(out.end(), env.done(), env.done() + envs);
  }
  return out;
}

TEST(VecEnv, ResultsDoNotDependOnTheThreadCount) { EXPECT_EQ(trace(6, 1, 120), trace(6, 2, 120)); }

// MuJoCo 3 and later collide with their own convex collider unless env.nativeccd is false
// (libccd's, as 2.2.2 always collides): on the terrains the two part within a second; 2.2.2,
// which has libccd's alone, ignores the key.
TEST(VecEnv, NativeccdChoosesTheCollidersOfTheTerrains) {
  const auto native = trace(4, 1, 50), libccd = trace(4, 1, 50, {"env.nativeccd=false"});
#if mjVERSION_HEADER >= 300
  EXPECT_NE(native, libccd);
#else
  EXPECT_EQ(native, libccd);
#endif
  EXPECT_EQ(libccd, trace(4, 1, 50, {"env.nativeccd=false"}));
}

// The blind teacher's privileged input: the parameters, velocities and failure flag alone.
TEST(VecEnv, WithoutAHeightMapThePrivilegedInputIsTwentyThreeWide) {
  VecEnv env(test::spec_with({"terrain.height_map=none", "terrain.types=[rough_slope]"}), 2, 1, 1);
  EXPECT_EQ(env.privileged_dim(), DomainParams::kDim + kStateDim + 1);
  EXPECT_EQ(env.privileged_dim(), 23);
}

TEST(VecEnv, NothingLeaksBetweenEnvs) {
  // Env 0 of a batch steps right after env N-1 on the same model copy; its trajectory must
  // match env 0 stepped alone, although the others have other masses, friction and locks.
  const int steps = 120;
  VecEnv a(test::spec_with({"failure.time=[0.1, 0.6]"}, "configs/env/failure.yaml"), 1, 1, 11);
  VecEnv b(test::spec_with({"failure.time=[0.1, 0.6]"}, "configs/env/failure.yaml"), 4, 1, 11);
  const auto actions = random_actions(4, steps, 9);
  for (int s = 0; s < steps; ++s) {
    const float* frame = actions.data() + static_cast<size_t>(s) * 4 * kNumJoints;
    a.step(frame);
    b.step(frame);
    ASSERT_TRUE(std::equal(a.obs(), a.obs() + kObsDim, b.obs())) << "step " << s;
    ASSERT_TRUE(std::equal(a.privileged(), a.privileged() + a.privileged_dim(), b.privileged())) << "step " << s;
  }
  EXPECT_GT(b.failures(0).flag + b.failures(1).flag, 0);  // locks were active during the run
}

TEST(VecEnv, HistoryIsTheLastObservationsOldestFirst) {
  VecEnv env(test::spec_with({}), 3, 2, 2);
  const auto actions = random_actions(3, 70, 4);
  std::vector<std::vector<float>> past;
  for (int s = 0; s < 70; ++s) {
    env.step(actions.data() + static_cast<size_t>(s) * 3 * kNumJoints);
    past.emplace_back(env.obs(), env.obs() + 3 * kObsDim);
  }
  const HistoryView h = env.history();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < h.length; ++k) {
      const float* got = h.data + i * h.env_stride + k * h.step_stride;
      const float* want = past[past.size() - h.length + k].data() + i * kObsDim;
      ASSERT_TRUE(std::equal(got, got + kObsDim, want)) << "env " << i << " slot " << k;
    }
}

TEST(VecEnv, TimeOutsAreReportedApartFromFalls) {
  VecEnv env(test::spec_with({"randomization.enabled=false", "env.episode_length_s=2"}), 1, 1, 1);
  const float stand[kNumJoints] = {};
  double sum = 0;
  for (int s = 1; s <= 100; ++s) {
    env.step(stand);
    sum += env.reward()[0];
    EXPECT_EQ(env.done()[0], s == 100);
    EXPECT_EQ(env.timeout()[0], s == 100);
  }
  EXPECT_EQ(env.episode_length()[0], 100);
  EXPECT_NEAR(env.episode_return()[0], sum, 1e-4);
  EXPECT_GT(sum, 0.0);
  EXPECT_LT(std::abs(env.episode_forward_velocity()[0]), 0.05);  // it stood (landing shifts it ~6 cm back)
  EXPECT_EQ(env.episode_time(0), 0.0);                           // reset already happened
}

TEST(VecEnv, FallsTerminateWithoutTimeOut) {
  // Targets at the joints' far ends fold the legs: the trunk comes down.
  VecEnv env(test::spec_with({"randomization.enabled=false"}), 1, 1, 1);
  const float limp[kNumJoints] = {-4, -4, -4, 4, -4, -4, -4, -4, -4, 4, -4, -4};
  int steps = 0;
  while (!env.done()[0] && steps < 500) env.step(limp), ++steps;
  EXPECT_TRUE(env.done()[0]);
  EXPECT_FALSE(env.timeout()[0]);
  EXPECT_LT(steps, 500);
}

// The power guard (env.termination.power_limit_w) ends an episode as a fall once the
// motor power has been over the limit at more physics steps than power_guard_s holds.
TEST(VecEnv, ThePowerGuardEndsAnEpisodeAsAFallWhenItsTimeOverTheLimitRunsOut) {
  // 1 W: the settling after the drop at reset is over it from the first physics step; 0.1 s
  // holds 20 steps of 5 ms, so the 21st trips it, in the sixth control step of four.
  VecEnv env(test::spec_with({"randomization.enabled=false", "env.termination.power_limit_w=1",
                              "env.termination.power_guard_s=0.1"}),
             1, 1, 1);
  const float stand[kNumJoints] = {};
  int steps = 0;
  while (!env.done()[0] && steps < 50) env.step(stand), ++steps;
  EXPECT_EQ(steps, 6);
  EXPECT_FALSE(env.timeout()[0]);
  // A limit no step reaches changes nothing, bit for bit; one that random actions on rough
  // ground do reach ends episodes that ran on without it.
  EXPECT_EQ(trace(4, 1, 80), trace(4, 1, 80, {"env.termination.power_limit_w=100000"}));
  EXPECT_NE(trace(4, 1, 80), trace(4, 1, 80, {"env.termination.power_limit_w=50"}));
}

// env.init.settle_s: an episode's first step finds the robot already standing, as deploy's
// start-up ramp leaves it, where without it the robot is still at its spawn height.
TEST(VecEnv, SettlingLeavesTheRobotStandingBeforeTheFirstStep) {
  const int n = 16;
  VecEnv dropped(test::spec_with({"randomization.enabled=false"}), n, 1, 1);
  VecEnv settled(test::spec_with({"randomization.enabled=false", "env.init.settle_s=2"}), n, 1, 1);
  const double spawn = dropped.spec().robot.spawn_height;
  int standing = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(dropped.data(i)->qpos[2], spawn, 1e-9) << i;
    const mjData* d = settled.data(i);
    if (d->qpos[2] < spawn - 0.05 && std::abs(d->qvel[2]) < 0.05) ++standing;
  }
  EXPECT_GE(standing, n / 2) << "U(0, 2 s) of standing leaves most robots down on their feet and still";
  EXPECT_LT(standing, n) << "and a few caught early, still settling";
}

TEST(VecEnv, RewardTermsAreReportedSeparatelyAndZeroScaleRemovesThem) {
  VecEnv env(test::spec_with({"reward.clip_negative=false", "reward.scales.power=0", "reward.scales.alive=0.5"}), 2, 1,
             8);
  const auto actions = random_actions(2, 30, 1);
  for (int s = 0; s < 30; ++s) {
    env.step(actions.data() + static_cast<size_t>(s) * 2 * kNumJoints);
    for (int i = 0; i < 2; ++i) {
      const float* t = env.reward_terms() + i * kNumRewardTerms;
      double sum = 0;
      for (int k = 0; k < kNumRewardTerms; ++k) sum += t[k];
      EXPECT_NEAR(sum, env.reward()[i], 1e-5);
      EXPECT_EQ(t[reward_term("power")], 0.0f);
      EXPECT_LT(t[reward_term("action_rate")], 0.0f);
      EXPECT_FLOAT_EQ(t[reward_term("alive")], 0.5f * 0.02f);  // the explicit bonus, when it has a scale
    }
  }
}

// No term pays for staying up: once it has landed from its spawn height (1 s), a robot holding
// its default pose earns at most 0.1 from any term over 4 s (unclipped; walking at the target
// earns 4 from the forward term alone), while the explicit alive bonus pays exactly its scale
// per second.
TEST(VecEnv, StandingStillEarnsNothingButTheExplicitAliveBonus) {
  VecEnv env(test::spec_with({"reward.clip_negative=false", "reward.scales.alive=1.0", "randomization.enabled=false"}),
             1, 1, 3);
  const float zero[kNumJoints] = {};
  std::array<double, kNumRewardTerms> sums{};
  for (int s = 0; s < 250; ++s) {
    env.step(zero);
    ASSERT_FALSE(env.done()[0]);
    for (int k = 0; k < kNumRewardTerms && s >= 50; ++k) sums[k] += env.reward_terms()[k];
  }
  double total = 0;
  const int alive = reward_term("alive");
  for (int k = 0; k < kNumRewardTerms; ++k) {
    if (k == alive) continue;
    EXPECT_LT(sums[k], 0.1) << reward_term_names()[k];
    total += sums[k];
  }
  EXPECT_LT(total, 0.1);
  EXPECT_NEAR(sums[alive], 4.0, 1e-3);
}

// The penalty curriculum's total: penalties (negative scales) weighted, the rest whole, clipped.
TEST(Reward, TotalWeightsOnlyThePenalties) {
  const EnvSpec spec = test::spec_with({});
  std::array<float, kNumRewardTerms> terms{};
  terms[reward_term("forward_velocity")] = 0.02f;
  terms[reward_term("yaw_rate")] = -0.03f;
  terms[reward_term("torque")] = -0.01f;
  EXPECT_NEAR(reward_total(spec.reward, terms.data(), 0.25), 0.01, 1e-7);
  EXPECT_EQ(reward_total(spec.reward, terms.data(), 1.0), 0.0f);  // clipped at 0
  terms[reward_term("forward_velocity")] = 0;                     // standing: nothing at any weight
  EXPECT_EQ(reward_total(spec.reward, terms.data(), 0.03), 0.0f);
}

// The forward term peaks at the target: faster than asked earns less than tracking, and
// standing nothing; with the slope at 0 it is RMA's min(vx, v*), flat above the target.
TEST(Reward, ForwardTermPeaksAtTheTarget) {
  EnvSpec spec = test::spec_with({});
  const float action[kNumJoints] = {};
  auto forward = [&](double vx) {
    RewardInputs in;
    in.lin_vel = {vx, 0, 0};
    in.action = in.prev_action = action;
    std::array<float, kNumRewardTerms> terms{};
    compute_reward(spec.reward, in, 0.02, terms.data());
    return terms[reward_term("forward_velocity")];
  };
  const double v = spec.reward.target_velocity;
  EXPECT_EQ(forward(0), 0.0f);
  EXPECT_GT(forward(v), forward(0.8 * v));
  EXPECT_GT(forward(v), forward(1.3 * v));
  EXPECT_GT(forward(1.3 * v), forward(2 * v));
  EXPECT_NEAR(forward(2 * v), 0.0f, 1e-7);  // twice the target pays what standing does
  EXPECT_LT(forward(3.5 * v), 0.0f);        // the first, fast gait costs
  spec.reward.overspeed_slope = 0;
  EXPECT_EQ(forward(3.5 * v), forward(v));
}

// joint_limits: nothing inside the middle share of each range, then each rad outside it.
TEST(Reward, JointLimitsCountOnlyTheRadiansOutsideTheSoftRanges) {
  double lo[kNumJoints], hi[kNumJoints], q[kNumJoints];
  std::fill(lo, lo + kNumJoints, -1.0);
  std::fill(hi, hi + kNumJoints, 1.0);
  std::fill(q, q + kNumJoints, 0.0);
  EXPECT_EQ(joint_limit_excess(q, lo, hi, 0.9), 0.0);
  q[0] = 0.85;  // inside the soft range [-0.9, 0.9]
  q[5] = -0.89;
  EXPECT_EQ(joint_limit_excess(q, lo, hi, 0.9), 0.0);
  q[0] = 0.95;  // 0.05 past the soft bound, still inside the hard one
  q[5] = -1.2;  // 0.3 past it
  EXPECT_NEAR(joint_limit_excess(q, lo, hi, 0.9), 0.35, 1e-12);
  EXPECT_NEAR(joint_limit_excess(q, lo, hi, 1.0), 0.2, 1e-12);  // soft 1: the hard range
}

// In the env: a robot holding its default pose pays nothing, one whose calf targets lie far
// past their stops pays, as MuJoCo's soft limits let the calves through.
TEST(VecEnv, JointLimitsCostACalfPressedPastItsStop) {
  VecEnv env(test::spec_with({"reward.clip_negative=false", "randomization.enabled=false"}), 1, 1, 3);
  const int term = reward_term("joint_limits");
  float action[kNumJoints] = {};
  for (int s = 0; s < 50; ++s) {
    env.step(action);
    EXPECT_EQ(env.reward_terms()[term], 0.0f) << "standing, step " << s;
  }
  for (int leg = 0; leg < 4; ++leg) action[3 * leg + 2] = -20;  // calf targets 5 rad below the default pose
  double cost = 0;
  for (int s = 0; s < 25 && !env.done()[0]; ++s) {
    env.step(action);
    cost += env.reward_terms()[term];
  }
  EXPECT_LT(cost, -0.01);
}

// stand_still: under a zero command a robot that moves its joints off the default pose
// pays; asked to walk, or with commands off (where the command reads zero), it does not.
TEST(VecEnv, StandStillCostsLeavingTheDefaultPoseUnderAZeroCommandOnly) {
  const std::vector<std::string> sets = {"reward.clip_negative=false", "randomization.enabled=false",
                                         "failure.enabled=false", "reward.scales.stand_still=-1.0"};
  const int term = reward_term("stand_still");
  auto cost = [&](const EnvSpec& spec, const std::optional<Command>& command, float target) {
    VecEnv env(spec, 1, 1, 3);
    if (command) env.set_command(0, CommandState{*command, 0, false});
    env.reset();
    float action[kNumJoints] = {};
    for (int leg = 0; leg < 4; ++leg)
      action[3 * leg + 1] = target;  // the thighs' targets, off the pose by `target` x 0.25 rad
    double sum = 0;
    for (int s = 0; s < 25 && !env.done()[0]; ++s) {
      env.step(action);
      sum += env.reward_terms()[term];
    }
    return sum;
  };
  const EnvSpec commands = test::spec_with(sets, "configs/train/failure_jt_cnn_commands.yaml");
  const Command zero{0, 0, 0}, walk{0.5, 0, 0};
  const double still = cost(commands, zero, 0), bent = cost(commands, zero, 1);
  EXPECT_LT(bent, still - 0.01) << "thighs bent under a zero command";
  EXPECT_LE(still, 0.0);
  EXPECT_EQ(cost(commands, walk, 1), 0.0) << "asked to walk";
  EXPECT_EQ(cost(test::spec_with(sets), std::nullopt, 1), 0.0) << "commands off";
}

// Commands on: o_t is 45 with the command last, where `info`'s layout (describe_env) puts it
// in o_t and in the privileged input, and every env's command lies in the configured ranges.
TEST(Commands, SitWhereTheLayoutSaysInTheObservationAndThePrivilegedInput) {
  const EnvSpec spec = test::spec_with({}, "configs/train/failure_jt_cnn_commands.yaml");
  VecEnv env(spec, 8, 1, 5);
  ASSERT_EQ(env.obs_dim(), 45);
  EXPECT_EQ(env.history().dim, 45);
  const nlohmann::json layout = describe_env(spec);
  EXPECT_EQ(layout["obs_dim"], 45);
  EXPECT_EQ(layout["privileged_dim"], env.privileged_dim());
  const int at = layout["obs_layout"]["command"][0], p_at = layout["privileged_layout"]["command"][0];
  EXPECT_EQ(layout["obs_layout"]["command"][1], 3);
  const CommandSpec& c = spec.task.commands;
  const float stand[8 * kNumJoints] = {};
  bool any_moving = false;
  for (int s = 0; s < 3; ++s) {
    for (int i = 0; i < env.num_envs(); ++i) {
      const Command& want = env.command(i);
      for (int k = 0; k < kCommandDim; ++k) {
        EXPECT_EQ(env.obs()[i * 45 + at + k], static_cast<float>(want[k])) << "env " << i << " value " << k;
        EXPECT_EQ(env.privileged()[i * env.privileged_dim() + p_at + k], static_cast<float>(want[k]));
      }
      EXPECT_TRUE(want[0] >= c.vx.first && want[0] <= c.vx.second);
      EXPECT_TRUE(want[1] >= c.vy.first && want[1] <= c.vy.second);
      EXPECT_TRUE(want[2] >= c.yaw_rate.first && want[2] <= c.yaw_rate.second);
      any_moving |= want[0] != 0;
    }
    env.step(stand);
  }
  EXPECT_TRUE(any_moving);
}

// obs.angular_velocity on: o_t ends with the base's body-frame angular velocity times its
// scale, after the command, where the layout says; it is the privileged input's (noise off),
// and it is the rate at which the base's orientation turns: over each physics step it is the
// rotation between the step's two quaternions (MuJoCo's mju_subQuat of qpos) over dt. The
// paper's o_t (the option off) keeps its 42 values.
TEST(Observation, TheAngularVelocitySitsWhereTheLayoutSaysAndIsTheBasesTurningRate) {
  const EnvSpec spec = test::spec_with(
      {"obs.angular_velocity=true", "obs.noise.angular_velocity=0", "task.commands.zero_share=0",
       "env.decimation=1"},  // control steps of one physics step, short enough to difference the orientation
      "configs/train/failure_jt_cnn_commands.yaml");
  VecEnv env(spec, 4, 1, 3);
  ASSERT_EQ(env.obs_dim(), 48);
  const nlohmann::json layout = describe_env(spec);
  EXPECT_EQ(layout["obs_dim"], 48);
  EXPECT_EQ(layout["obs_layout"]["command"][0], 42);
  const int at = layout["obs_layout"]["angular_velocity"][0],
            p_at = layout["privileged_layout"]["base_angular_velocity"][0];
  EXPECT_EQ(at, 45);
  EXPECT_EQ(layout["obs_layout"]["angular_velocity"][1], 3);
  const double scale = spec.obs.scale_angular_velocity, dt = spec.task.control_dt();
  ASSERT_GT(scale, 0);
  const int root = env.scene().robot().root_qpos + 3;
  auto quat = [&](int i) { return std::vector<double>(env.data(i)->qpos + root, env.data(i)->qpos + root + 4); };
  const std::vector<float> actions = random_actions(4, 40, 11);
  double worst = 0, turned = 0;
  for (int s = 0; s < 40; ++s) {
    std::vector<std::vector<double>> before;
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 3; ++k)
        ASSERT_FLOAT_EQ(env.obs()[i * 48 + at + k],
                        static_cast<float>(scale * env.privileged()[i * env.privileged_dim() + p_at + k]));
      before.push_back(quat(i));
    }
    std::vector<float> a(actions.begin() + s * 4 * kNumJoints, actions.begin() + (s + 1) * 4 * kNumJoints);
    for (auto& x : a) x *= 0.3f;  // a gentle random gait: the base turns, and the rate is smooth enough to sample
    env.step(a.data());
    for (int i = 0; i < 4; ++i) {
      if (env.done()[i]) continue;
      double rotation[3];
      mju_subQuat(rotation, quat(i).data(), before[i].data());  // body frame: before * exp(rotation) = after
      for (int k = 0; k < 3; ++k) {
        // MuJoCo's Euler step turns the orientation by the step's new angular velocity.
        worst = std::max(worst, std::abs(rotation[k] / dt - env.obs()[i * 48 + at + k] / scale));
        turned = std::max(turned, std::abs(rotation[k] / dt));
      }
    }
  }
  EXPECT_GT(turned, 0.3) << "the base hardly turned: the check below would say little";
  EXPECT_LT(worst, 1e-3 * turned) << "rad/s";
  EXPECT_EQ(VecEnv(test::spec_with({"obs.angular_velocity=true"}), 1, 1, 1).obs_dim(), 45);
}

// A command lasts resample_s and is drawn afresh at each multiple of it (and at each reset).
TEST(Commands, AreResampledAtTheConfiguredInterval) {
  VecEnv env(test::spec_with({"task.commands.resample_s=0.2", "task.commands.zero_share=0",
                              "randomization.enabled=false", "failure.enabled=false"},
                             "configs/train/failure_jt_cnn_commands.yaml"),
             1, 1, 2);
  const float stand[kNumJoints] = {};
  const int interval = 10;  // 0.2 s of 0.02 s steps
  std::vector<int> changes;
  Command last = env.command(0);
  for (int s = 1; s <= 45; ++s) {
    env.step(stand);
    ASSERT_FALSE(env.done()[0]);
    if (env.command(0) != last) changes.push_back(s);
    last = env.command(0);
  }
  EXPECT_EQ(changes, (std::vector<int>{interval, 2 * interval, 3 * interval, 4 * interval}));
}

// Heading mode: the yaw-rate command is the gain times the heading error, clamped.
TEST(Commands, HeadingModeTurnsTowardTheHeading) {
  CommandSpec c;
  c.yaw_rate = {-1, 1};
  c.heading_gain = 0.5;
  EXPECT_NEAR(heading_yaw_rate(c, 0.4, 0.0), 0.2, 1e-12);
  EXPECT_NEAR(heading_yaw_rate(c, -0.4, 0.0), -0.2, 1e-12);
  EXPECT_EQ(heading_yaw_rate(c, 3.0, 0.0), 1.0);                                // clamped
  EXPECT_NEAR(heading_yaw_rate(c, 3.0, -3.0), -0.5 * (2 * M_PI - 6.0), 1e-12);  // the short way round
}

// A pinned heading-hold command: the yaw rate the robot sees is the gain times its heading
// error to the heading at the reset plus the pinned offset, and the pin outlasts resampling.
TEST(Commands, APinnedHeadingHoldAsksTheYawRateOfTheHeadingError) {
  const EnvSpec spec =
      test::spec_with({"task.commands.resample_s=0.1", "randomization.enabled=false", "failure.enabled=false"},
                      "configs/train/failure_jt_cnn_commands.yaml");
  VecEnv env(spec, 1, 1, 4);
  CommandState hold;
  hold.command = {0.5, 0, 0};
  hold.heading = 0.8;  // rad from the spawn heading (0)
  hold.hold_heading = true;
  env.set_command(0, hold);
  env.reset();
  const float stand[kNumJoints] = {};
  for (int s = 0; s < 20; ++s) {
    const double yaw = yaw_of(env.data(0)->qpos + env.scene().robot().root_qpos + 3);
    EXPECT_NEAR(env.command(0)[2], heading_yaw_rate(spec.task.commands, 0.8, yaw), 1e-9) << "step " << s;
    EXPECT_EQ(env.command(0)[0], 0.5);
    env.step(stand);
  }
  EXPECT_NEAR(env.command(0)[2], 0.4, 0.05);  // standing: the error stays 0.8 rad
}

// The tracking rule: standing when asked to walk at 0.3 m/s or more earns at most 5 % of
// tracking (here nothing), walking faster or slower than asked, or turning otherwise, earns
// less than tracking, and a zero command pays for standing still.
TEST(Reward, CommandTrackingPaysForTheCommandOnly) {
  const EnvSpec spec = test::spec_with({}, "configs/train/failure_jt_cnn_commands.yaml");
  const float action[kNumJoints] = {};
  auto tracking = [&](const Command& c, std::array<double, 3> v, double wz) {
    RewardInputs in;
    in.lin_vel = v;
    in.ang_vel = {0, 0, wz};
    in.command = c;
    in.action = in.prev_action = action;
    std::array<float, kNumRewardTerms> terms{};
    return compute_reward(spec.reward, in, 0.02, terms.data());
  };
  for (const Command& c :
       std::vector<Command>{{0.3, 0, 0}, {-0.5, 0, 0}, {1.0, 0, 0.5}, {0, 0.3, 0}, {0.25, 0.2, -1}}) {
    const float track = tracking(c, {c[0], c[1], 0}, c[2]);
    EXPECT_GT(track, 0.0f);
    EXPECT_LE(tracking(c, {0, 0, 0}, 0), 0.05f * track) << c[0] << " " << c[1];
    for (double f : {1.2, 1.5, 2.0}) EXPECT_LT(tracking(c, {f * c[0], f * c[1], 0}, f * c[2]), track) << f;
    EXPECT_LT(tracking(c, {0.8 * c[0], 0.8 * c[1], 0}, 0.8 * c[2]), track);
    EXPECT_LT(tracking(c, {c[0], c[1], 0}, c[2] + 0.3), track);
  }
  const float still = tracking({0, 0, 0}, {0, 0, 0}, 0);
  EXPECT_GT(still, 0.0f);
  EXPECT_LT(tracking({0, 0, 0}, {0.2, 0, 0}, 0), still);
  EXPECT_LT(tracking({0, 0, 0}, {0, 0, 0}, 0.3), still);
  EXPECT_LE(tracking({0, 0, 1.0}, {0, 0, 0}, 0), 0.0f);  // asked to turn in place, standing
}

TEST(VecEnv, NonFiniteActionsEndTheEpisodeWithFiniteObservations) {
  VecEnv env(test::spec_with({}), 1, 1, 1);
  float bad[kNumJoints] = {};
  bad[4] = std::numeric_limits<float>::quiet_NaN();
  env.step(bad);
  EXPECT_TRUE(env.done()[0]);
  EXPECT_FALSE(env.timeout()[0]);
  for (int k = 0; k < kObsDim; ++k) EXPECT_TRUE(std::isfinite(env.obs()[k]));
  const SimFaultCounts faults = env.sim_faults();  // counted by its cause, and only there
  for (int k = 0; k < kNumSimFaults; ++k)
    EXPECT_EQ(faults[k], k == static_cast<int>(SimFault::kNonFiniteAction) ? 1 : 0);
}

}  // namespace
}  // namespace ftquad

namespace ftquad {
namespace {

TEST(VecEnv, RobotsSpawnOnTheirTilesAboveTheTerrain) {
  VecEnv env(test::spec_with({"terrain.types=[smooth_slope, stairs]", "terrain.levels=3"}), 4, 1, 6);
  env.set_tile(1, 2, 1);
  const std::vector<float> stand(4 * kNumJoints,
                                 0.0f);  // every env's action (AddressSanitizer: one env's was read past)
  for (int s = 0; s < 2; ++s) {
    env.reset();
    for (int i = 0; i < 4; ++i) {
      const auto tile = env.tile(i);
      EXPECT_EQ(tile[1], i % 2);  // columns by env index
      const auto c = env.terrain().tile_center(tile[0], tile[1]);
      const mjtNum* base = env.data(i)->qpos;
      EXPECT_LE(std::abs(base[0] - c[0]), 0.5);
      EXPECT_LE(std::abs(base[1] - c[1]), 0.5);
      EXPECT_NEAR(base[2] - env.terrain().height(base[0], base[1]), 0.42, 1e-6);
    }
    EXPECT_EQ(env.tile(1), (std::array<int, 2>{2, 1}));
    env.step(stand.data());
  }
  EXPECT_GT(env.terrain().height(env.data(1)->qpos[0], env.data(1)->qpos[1]), 0.1);  // on the top stairs' platform
}

}  // namespace
}  // namespace ftquad
