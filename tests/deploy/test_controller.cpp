// Deployment: the controller's observations and history against the env, softlock, the
// safety supervisor, and the shipped policy walking the in-process robot.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/control/controller.h"
#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/deploy/robots/realtime.h"
#include "ftquad/deploy/robots/sim_server.h"
#include "ftquad/deploy/wire/history.h"
#include "ftquad/env/observation.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::MotorCommand;
using deploy::RobotMode;
using deploy::RobotState;

using test::ScriptedRobot;

RobotState state_of(const VecEnv& env) {
  RobotState s;
  const mjData* d = env.data(0);
  const RobotIndex& r = env.scene().robot();
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[j] = d->qpos[r.qpos[j]];
    s.qdot[j] = d->qvel[r.dof[j]];
  }
  for (int k = 0; k < 4; ++k) s.quat[k] = d->qpos[r.root_qpos + 3 + k];
  for (int k = 0; k < 3; ++k) s.gyro[k] = d->qvel[r.root_dof + 3 + k];  // a free joint's: body frame, as an IMU's
  s.contacts = env.contacts(0);
  return s;
}

// The paper's o_t, and with obs.angular_velocity the gyroscope's reading at its end.
class ControllerObservation : public testing::TestWithParam<bool> {};

TEST_P(ControllerObservation, ObservationsAndHistoryMatchTheEnvForTheSameStates) {
  const EnvSpec spec =
      test::spec_with({"obs.noise.q=0", "obs.noise.qdot=0", "obs.noise.gravity=0", "obs.noise.angular_velocity=0",
                       std::string("obs.angular_velocity=") + (GetParam() ? "true" : "false")});
  VecEnv env(spec, 1, 1, 7);
  const int dim = env.obs_dim();
  ASSERT_EQ(dim, GetParam() ? kObsDim + 3 : kObsDim);
  env.reset();
  deploy::DeployInfo info;
  info.joints = spec.robot.joints;
  info.default_pose = spec.robot.default_pose;
  info.joint_lower.fill(-10);
  info.joint_upper.fill(10);
  info.action_clip = 100;
  info.control_dt = spec.task.control_dt();
  info.history = spec.task.history;
  info.obs = spec.obs;
  std::vector<float> action(kNumJoints);
  int step = 0;
  auto policy = [&](const float*, float* a) {  // the sine controller's actions, also given to the env
    for (int j = 0; j < kNumJoints; ++j) a[j] = action[j] = static_cast<float>(0.4 * std::sin(0.3 * step + j));
  };
  ScriptedRobot robot;
  deploy::DeployOptions options;
  options.startup_s = 0;
  options.realtime = false;
  deploy::Controller controller(info, policy, robot, options);
  const HistoryView h = env.history();
  for (step = 0; step < 60; ++step) {
    robot.next = state_of(env);
    controller.tick(robot.next, false);
    ASSERT_EQ(controller.phase(), deploy::Phase::kPolicy);
    for (int i = 0; i < dim; ++i)
      ASSERT_EQ(controller.observation()[i], env.obs()[i]) << "step " << step << " value " << i;
    for (int k = 0; k < h.length; ++k)
      for (int i = 0; i < dim; ++i)
        ASSERT_EQ(controller.history().data()[k * dim + i], env.history().data[k * h.step_stride + i])
            << "step " << step;
    env.step(action.data());
    ASSERT_FALSE(env.done()[0]);
  }
}

INSTANTIATE_TEST_SUITE_P(Controller, ControllerObservation, testing::Bool(), [](const testing::TestParamInfo<bool>& p) {
  return p.param ? "WithTheAngularVelocity" : "ThePapers";
});

TEST(Controller, SoftlockClampsTheCommandedTargetFromItsTimeOn) {
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  const deploy::DeployInfo& info = exported.info();
  float push = 0;  // the policy asks FR_thigh to go far up or down
  auto policy = [&](const float*, float* a) {
    std::fill(a, a + kNumJoints, 0.0f);
    a[1] = push;
  };
  ScriptedRobot robot;
  deploy::DeployOptions options;
  options.startup_s = 0;
  options.realtime = false;
  options.softlocks = {
      parse_failure_event("--softlock", "FR_thigh@0.09:0.05", FailureKind::kSoftLock, test::spec_with({}).robot)};
  deploy::Controller controller(info, policy, robot, options);
  RobotState s;
  s.q = info.default_pose;
  s.q[1] = 0.9;
  s.contacts.fill(true);
  push = 2;
  for (int k = 0; k < 5; ++k)
    EXPECT_DOUBLE_EQ(controller.tick(s, false).q[1], info.default_pose[1] + info.action_scale * 2) << "before 0.09 s";
  EXPECT_DOUBLE_EQ(controller.tick(s, false).q[1], 0.95) << "t = 0.1 s, past 0.09: clamped to 0.9 + 0.05";
  s.q[1] = 1.3;  // theta_bar stays the angle at the failure time
  push = -2;
  const MotorCommand c = controller.tick(s, false);
  EXPECT_DOUBLE_EQ(c.q[1], 0.85);
  EXPECT_DOUBLE_EQ(c.q[0], info.default_pose[0]) << "other joints are untouched";
  EXPECT_TRUE(controller.softlocks().active[0]);
  EXPECT_THROW(parse_failure_event("--softlock", "FR_knee@1", FailureKind::kSoftLock, test::spec_with({}).robot),
               InputError);
}

// Safety: each trigger switches the controller to damping, says why, and stays there.
struct SafetyCase {
  std::string reason;
  std::function<void(RobotState&)> corrupt_state;
  bool nan_action, stale, late;
};

void PrintTo(const SafetyCase& c, std::ostream* os) { *os << c.reason; }  // test names, not bytes

class Safety : public ::testing::TestWithParam<SafetyCase> {};

TEST_P(Safety, TriggerLeadsToDamping) {
  const SafetyCase& c = GetParam();
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  bool poison = false;
  auto policy = [&](const float* h, float* a) {
    exported.act(h, a);
    if (poison) a[3] = std::nanf("");
  };
  ScriptedRobot robot;
  deploy::DeployOptions options;
  options.startup_s = 0.1;
  options.realtime = false;
  deploy::Controller controller(exported.info(), policy, robot, options);
  RobotState s;
  s.q = exported.info().default_pose;
  s.contacts.fill(true);
  for (int k = 0; k < 10; ++k) {  // healthy ticks: start-up, then the policy
    ASSERT_NE(controller.tick(s, false).mode, RobotMode::kDamping);
  }
  ASSERT_EQ(controller.phase(), deploy::Phase::kPolicy);
  const RobotState healthy = s;
  if (c.corrupt_state) c.corrupt_state(s);
  poison = c.nan_action;
  MotorCommand command;
  for (int k = 0; k < 6 && controller.phase() != deploy::Phase::kDamping; ++k) {
    command = controller.tick(c.stale ? std::nullopt : std::optional<RobotState>(s), c.late);
  }
  EXPECT_EQ(command.mode, RobotMode::kDamping);
  ASSERT_EQ(controller.events().size(), 1u);
  EXPECT_EQ(controller.events()[0].reason, c.reason) << controller.events()[0].detail;
  poison = false;
  EXPECT_EQ(controller.tick(healthy, false).mode, RobotMode::kDamping) << "latched";
}

INSTANTIATE_TEST_SUITE_P(
    Triggers, Safety,
    ::testing::Values(SafetyCase{"nan_observation", [](RobotState& s) { s.qdot[5] = NAN; }, false, false, false},
                      SafetyCase{"nan_action", nullptr, true, false, false},
                      SafetyCase{"joint_limit", [](RobotState& s) { s.q[2] = 1.0; }, false, false, false},
                      SafetyCase{"tilt",
                                 [](RobotState& s) {
                                   s.quat = {std::cos(0.6), std::sin(0.6), 0, 0};
                                 },
                                 false, false, false},
                      SafetyCase{"stale_state", nullptr, false, true, false},
                      SafetyCase{"missed_deadlines", nullptr, false, false, true}),
    [](const auto& info) { return info.param.reason; });

TEST(Controller, ShippedPolicyWalksTheInProcessRobotThroughASoftlock) {
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  deploy::SimRobot sim(test::spec_with({}), {});
  deploy::InProcessRobot robot(sim, exported.info().control_dt);
  deploy::DeployOptions options;
  options.seconds = 8;
  options.realtime = false;
  options.softlocks = {
      parse_failure_event("--softlock", "FR_thigh@3", FailureKind::kSoftLock, test::spec_with({}).robot)};
  deploy::Controller controller(
      exported.info(), [&](const float* h, float* a) { exported.act(h, a); }, robot, options);
  const nlohmann::json log = controller.run();
  const auto& summary = log["summary"];
  EXPECT_TRUE(summary["survived"].get<bool>()) << log["events"].dump();
  EXPECT_GT(summary["distance_m"].get<double>(), 1.0) << summary.dump();
  EXPECT_EQ(log["ticks"].size(), 400u);
  ASSERT_TRUE(log["softlocks"][0]["fired"].get<bool>());
  const double center = log["softlocks"][0]["center"].get<double>();
  // A softlock clamps the target only: the PD (kp 20) gives way under the gait's load (0.33
  // rad here, 6.6 N m; 0.2 under the policy shipped before the power guard), where a free
  // thigh swings through most of its 4.4 rad range.
  EXPECT_LT(std::abs(sim.state().q[1] - center), 0.5) << "the softlocked joint stays near its angle at 3 s";
}

}  // namespace
}  // namespace ftquad
