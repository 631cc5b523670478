// Deployment: export parity, observation parity with the env, softlock, the safety
// supervisor, the UDP protocol and its robustness, and runs of the controller.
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

#include "ftquad/common/error.h"
#include "ftquad/deploy/controller.h"
#include "ftquad/deploy/history.h"
#include "ftquad/deploy/policy_export.h"
#include "ftquad/deploy/realtime.h"
#include "ftquad/deploy/sim_server.h"
#include "ftquad/env/observation.h"
#include "deploy_helpers.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::MotorCommand;
using deploy::RobotMode;
using deploy::RobotState;

// The exported module against the training networks on the same histories.
void expect_export_parity(const std::string& checkpoint) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "policy.ts").string();
  deploy::export_policy(checkpoint, out);
  rl::LoadedPolicy trained = rl::load_policy(checkpoint);
  deploy::ExportedPolicy exported(out);
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  const auto history = torch::randn({16, 50, trained.agent->spec().obs_dim}) * 2;
  const auto expected = trained.agent->act(history.select(1, -1), history, {}, true);
  const auto actual = exported.forward(history);
  ASSERT_EQ(actual.sizes(), expected.sizes());
  EXPECT_LT((actual - expected).abs().max().item<float>(), 1e-5);
  EXPECT_GT(expected.abs().max().item<float>(), 1e-2) << "the actions are not trivially zero";
  // The single-history call the controller uses gives the same as row 0 of the batch.
  std::vector<float> one(kNumJoints);
  const auto first = history[0].contiguous();
  exported.act(first.data_ptr<float>(), one.data());
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(one[j], expected[0][j].item<float>(), 1e-5);
}

// A damaged policy.pt or export (bytes flipped, or cut short) loads or is an InputError,
// never another exception or a crash: 40 damaged copies of each, from a fixed seed.
TEST(Export, DamagedPoliciesAndExportsAreInputErrors) {
  test::ScratchDir dir;
  const std::string ts = (dir.path / "p.ts").string();
  deploy::export_policy(test::source_path(test::kShippedPolicy), ts);
  std::mt19937 rng(11);
  int refused = 0;
  for (const std::string& original : {test::source_path(test::kShippedPolicy), ts}) {
    std::ifstream in(original, std::ios::binary);
    const std::string bytes(std::istreambuf_iterator<char>(in), {});
    for (int k = 0; k < 40; ++k) {
      std::string damaged = bytes;
      if (k % 4 == 0) {
        damaged.resize(rng() % bytes.size());
      } else {
        for (int flips = 1 + static_cast<int>(rng() % 8); flips > 0; --flips) damaged[rng() % bytes.size()] ^= static_cast<char>(1 + rng() % 255);
      }
      const std::string path = dir.write("damaged.pt", damaged);
      try {
        if (original == ts) {
          deploy::ExportedPolicy p(path);
        } else {
          rl::load_policy(path);
        }
      } catch (const InputError&) {
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "copy " << k << " of " << original << ": " << e.what();
      }
    }
  }
  EXPECT_GT(refused, 20);  // most damage is seen (flips inside tensor data may load)
}

// fuzz_checkpoint's finding: LibTorch's TorchScript parser crashed (SIGSEGV) on this damaged
// checkpoint. Its damaged entry fails the zip's CRC-32, checked before LibTorch parses it.
TEST(Export, ACheckpointThatCrashedLibTorchsParserIsAnInputErrorNamingItsEntry) {
  try {
    rl::load_policy(test::source_path("fuzz/corpus/checkpoint/regression_libtorch_script_parser_segv"));
    ADD_FAILURE() << "the damaged checkpoint was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the zip entry 'iter_000001.pt/code/__torch__/___torch_mangle_17.py.debug_pkl' fails its CRC-32"),
              std::string::npos) << e.what();
  }
}

// A NaN in a weight or a normaliser loads as a valid tensor; it must not reach the robot.
TEST(Export, NonFiniteWeightsAreInputErrorsNamingThePart) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({});
  for (const char* part : {"pi", "obs_norm"}) {
    rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
    {
      torch::NoGradGuard no_grad;
      if (std::string(part) == "pi") {
        agent->pi->parameters()[0].view(-1)[3] = std::nan("");
      } else {
        agent->obs_norm->mean[2] = std::numeric_limits<float>::infinity();
      }
    }
    const std::string path = (dir.path / (std::string(part) + ".pt")).string();
    rl::save_policy(path, agent, true, cfg.dump());
    try {
      rl::load_policy(path);
      ADD_FAILURE() << part << ": a non-finite value was loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(part) + "' holds non-finite values"), std::string::npos) << e.what();
    }
  }
}

TEST(Export, ShippedCnnStudentMatchesTheTrainingNetworks) { expect_export_parity(test::source_path(test::kShippedPolicy)); }

TEST(Export, TcnStudentWithNormaliserMatchesTheTrainingNetworks) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({"networks.adaptor.kind=tcn"});
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  {
    torch::NoGradGuard no_grad;
    torch::manual_seed(5);
    agent->obs_norm->mean.uniform_(-1, 1);
    agent->obs_norm->var.uniform_(0.2, 3);
  }
  const std::string path = (dir.path / "tcn.pt").string();
  rl::save_policy(path, agent, true, cfg.dump());
  expect_export_parity(path);
}

TEST(Export, StoresWhatDeploymentNeeds) {
  test::ScratchDir dir;
  const deploy::ExportedPolicy p(test::exported_shipped_policy(dir));
  const deploy::DeployInfo& d = p.info();
  const RobotSpec robot = test::spec_with({}).robot;
  EXPECT_EQ(d.joints, robot.joints);
  EXPECT_EQ(d.default_pose, robot.default_pose);
  EXPECT_EQ(d.kp[4], robot.kp);
  EXPECT_EQ(d.kd[4], robot.kd);
  EXPECT_EQ(d.action_scale, robot.action_scale);
  EXPECT_DOUBLE_EQ(d.control_dt, 0.02);
  EXPECT_EQ(d.history, 50);
  EXPECT_DOUBLE_EQ(d.obs.scale_qdot, 0.05);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT(d.joint_lower[j], d.joint_upper[j]);
}

// A command policy's export says it takes a command and where (o_t[42:45]), runs on
// 45-wide histories as its networks do, and a controller refuses it without a command
// source, as it refuses a source for a policy that takes none.
TEST(Export, RecordsWhetherThePolicyTakesACommandAndDeployRefusesAMismatch) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({}, "configs/train/failure_jt_cnn_commands.yaml");
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  const std::string path = (dir.path / "commands.pt").string(), out = (dir.path / "commands.ts").string();
  rl::save_policy(path, agent, true, cfg.dump());
  expect_export_parity(path);
  deploy::export_policy(path, out);
  const torch::jit::Module m = torch::jit::load(out);
  EXPECT_EQ(m.attr("takes_command").toInt(), 1);
  EXPECT_EQ(m.attr("command_offset").toInt(), 42);
  EXPECT_EQ(m.attr("obs_dim").toInt(), 45);
  EXPECT_EQ(m.attr("obs_layout").toListRef().back().toStringRef(), "command");
  const deploy::ExportedPolicy with(out), without(test::exported_shipped_policy(dir));
  EXPECT_TRUE(with.info().commands);
  EXPECT_FALSE(without.info().commands);
  EXPECT_THROW(deploy::require_command_match(with.info(), false), InputError);
  EXPECT_THROW(deploy::require_command_match(without.info(), true), InputError);
  EXPECT_NO_THROW(deploy::require_command_match(with.info(), true));
  EXPECT_NO_THROW(deploy::require_command_match(without.info(), false));
}

TEST(Export, RefusesTeachersAndFilesThatAreNotExports) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({});
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  const std::string teacher = (dir.path / "teacher.pt").string();
  rl::save_policy(teacher, agent, false, cfg.dump());
  EXPECT_THROW(deploy::export_policy(teacher, (dir.path / "t.ts").string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "t.ts"));
  EXPECT_THROW(deploy::ExportedPolicy(test::source_path(test::kShippedPolicy)), InputError) << "policy.pt is not policy.ts";
  EXPECT_THROW(deploy::ExportedPolicy(dir.write("x.ts", "not a module")), InputError);
  EXPECT_THROW(deploy::ExportedPolicy((dir.path / "missing.ts").string()), InputError);
}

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
  s.contacts = env.contacts(0);
  return s;
}

TEST(Controller, ObservationsAndHistoryMatchTheEnvForTheSameStates) {
  const EnvSpec spec = test::spec_with({"obs.noise.q=0", "obs.noise.qdot=0", "obs.noise.gravity=0"});
  VecEnv env(spec, 1, 1, 7);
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
    for (int i = 0; i < kObsDim; ++i) ASSERT_EQ(controller.observation()[i], env.obs()[i]) << "step " << step << " value " << i;
    for (int k = 0; k < h.length; ++k)
      for (int i = 0; i < kObsDim; ++i)
        ASSERT_EQ(controller.history().data()[k * kObsDim + i], env.history().data[k * h.step_stride + i]) << "step " << step;
    env.step(action.data());
    ASSERT_FALSE(env.done()[0]);
  }
}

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
  options.softlocks = {parse_failure_event("--softlock", "FR_thigh@0.09:0.05", FailureKind::kSoftLock, test::spec_with({}).robot)};
  deploy::Controller controller(info, policy, robot, options);
  RobotState s;
  s.q = info.default_pose;
  s.q[1] = 0.9;
  s.contacts.fill(true);
  push = 2;
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(controller.tick(s, false).q[1], info.default_pose[1] + info.action_scale * 2) << "before 0.09 s";
  EXPECT_DOUBLE_EQ(controller.tick(s, false).q[1], 0.95) << "t = 0.1 s, past 0.09: clamped to 0.9 + 0.05";
  s.q[1] = 1.3;  // theta_bar stays the angle at the failure time
  push = -2;
  const MotorCommand c = controller.tick(s, false);
  EXPECT_DOUBLE_EQ(c.q[1], 0.85);
  EXPECT_DOUBLE_EQ(c.q[0], info.default_pose[0]) << "other joints are untouched";
  EXPECT_TRUE(controller.softlocks().active[0]);
  EXPECT_THROW(parse_failure_event("--softlock", "FR_knee@1", FailureKind::kSoftLock, test::spec_with({}).robot), InputError);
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
                      SafetyCase{"tilt", [](RobotState& s) { s.quat = {std::cos(0.6), std::sin(0.6), 0, 0}; }, false, false, false},
                      SafetyCase{"stale_state", nullptr, false, true, false},
                      SafetyCase{"missed_deadlines", nullptr, false, false, true}),
    [](const auto& info) { return info.param.reason; });

TEST(Protocol, RoundTripsAndRejectsMalformedPackets) {
  deploy::StatePacket s;
  s.seq = 7;
  s.tick = 123456789012ull;
  s.q[3] = 0.25f;
  s.contacts = 0b1010;
  s.rejected_commands = 4;
  const auto bytes = deploy::encode(s);
  ASSERT_EQ(bytes.size(), deploy::kStateSize);
  deploy::StatePacket back;
  ASSERT_EQ(deploy::decode(bytes.data(), bytes.size(), back), deploy::PacketError::kNone);
  EXPECT_EQ(back.tick, s.tick);
  EXPECT_EQ(back.q[3], 0.25f);
  EXPECT_EQ(back.contacts, 0b1010);
  EXPECT_EQ(back.rejected_commands, 4u);

  deploy::CommandPacket c;
  c.seq = 9;
  c.kp.fill(20);
  auto cmd = deploy::encode(c);
  ASSERT_EQ(cmd.size(), deploy::kCommandSize);
  deploy::CommandPacket cb;
  ASSERT_EQ(deploy::decode(cmd.data(), cmd.size(), cb), deploy::PacketError::kNone);
  EXPECT_EQ(cb.seq, 9u);
  EXPECT_EQ(cb.kp[11], 20.0f);

  EXPECT_EQ(deploy::decode(cmd.data(), cmd.size() - 1, cb), deploy::PacketError::kSize);
  EXPECT_EQ(deploy::decode(bytes.data(), bytes.size(), cb), deploy::PacketError::kSize) << "a state packet is no command";
  auto bad = cmd;
  bad[0] ^= 1;
  EXPECT_EQ(deploy::decode(bad.data(), bad.size(), cb), deploy::PacketError::kMagic);
  bad = cmd;
  bad[20] ^= 0x40;
  EXPECT_EQ(deploy::decode(bad.data(), bad.size(), cb), deploy::PacketError::kChecksum);
  c.kd[2] = NAN;
  bad = deploy::encode(c);  // a valid checksum over a NaN
  EXPECT_EQ(deploy::decode(bad.data(), bad.size(), cb), deploy::PacketError::kNotFinite);
  EXPECT_EQ(cb.seq, 9u) << "a rejected packet leaves the output alone";
}

// `value` (a RobotState or a MotorCommand) sent as packet `seq`: its bytes in hex, once they
// have decoded into `back`, whose bytes are the same.
template <typename Packet, typename Value>
std::string wire_hex(const Value& value, uint32_t seq, Value& back) {
  const auto bytes = deploy::encode(deploy::to_packet(value, seq));
  Packet p;
  EXPECT_EQ(deploy::decode(bytes.data(), bytes.size(), p), deploy::PacketError::kNone);
  back = deploy::from_packet(p);
  EXPECT_EQ(deploy::encode(deploy::to_packet(back, seq)), bytes);
  std::string h;
  char b[3];
  for (uint8_t x : bytes) std::snprintf(b, sizeof b, "%02x", x), h += b;
  return h;
}

// Version 1 of the wire format, byte for byte: a state and a command with every field set,
// through the robot interface's conversions and back (a change here breaks every robot and
// controller in use).
TEST(Protocol, AStateAndACommandHaveVersionOnesBytesAndConvertBack) {
  RobotState s;
  s.tick = 123456789012;
  s.mode = RobotMode::kPd;
  for (int j = 0; j < kNumJoints; ++j) s.q[j] = 0.25 * j - 1, s.qdot[j] = 0.5 * j;
  s.quat = {0.5, 0.5, -0.5, 0.5};
  s.gyro = {1, 2, 3};
  s.accel = {-1, -2, 9.75};
  s.foot_force = {10, 20, 30, 40};
  s.contacts = {true, false, true, true};
  s.position = {1.5, -2.25, 0.25};
  s.velocity = {0.5, 0, -0.125};
  s.command_seq = 41;
  s.rejected_commands = 3;
  RobotState back;
  EXPECT_EQ(wire_hex<deploy::StatePacket>(s, 7, back),
            "46545153010007000000141a99be1c00000001000080bf000040bf000000bf000080be000000000000803e0000003f00"
            "00403f0000803f0000a03f0000c03f0000e03f000000000000003f0000803f0000c03f00000040000020400000404000"
            "00604000008040000090400000a0400000b0400000003f0000003f000000bf0000003f0000803f000000400000404000"
            "0080bf000000c000001c41000020410000a0410000f041000020420d0000c03f000010c00000803e0000003f00000000"
            "000000be2900000003000000fa2c0492");
  EXPECT_EQ(back.q, s.q);
  EXPECT_EQ(back.contacts, s.contacts);
  EXPECT_EQ(back.mode, s.mode);

  MotorCommand c, c_back;
  for (int j = 0; j < kNumJoints; ++j) c.q[j] = 0.125 * j, c.qdot[j] = -0.25 * j, c.kp[j] = 20 + j, c.kd[j] = 0.5, c.tau[j] = j - 6;
  EXPECT_EQ(wire_hex<deploy::CommandPacket>(c, 9, c_back),
            "4654514301000900000001000000000000003e0000803e0000c03e0000003f0000203f0000403f0000603f0000803f00"
            "00903f0000a03f0000b03f00000080000080be000000bf000040bf000080bf0000a0bf0000c0bf0000e0bf000000c000"
            "0010c0000020c0000030c00000a0410000a8410000b0410000b8410000c0410000c8410000d0410000d8410000e04100"
            "00e8410000f0410000f8410000003f0000003f0000003f0000003f0000003f0000003f0000003f0000003f0000003f00"
            "00003f0000003f0000003f0000c0c00000a0c0000080c0000040c0000000c0000080bf000000000000803f0000004000"
            "004040000080400000a040ca798b2a");
  EXPECT_EQ(c_back.tau, c.tau);
  EXPECT_EQ(deploy::crc32(reinterpret_cast<const uint8_t*>("123456789"), 9), 0xCBF43926u);  // CRC-32's check value
}

TEST(Protocol, AKeyTagsEveryPacketAndRefusesPacketsWithoutItsTag) {
  const deploy::PacketAuth key(std::vector<uint8_t>(32, 7)), other(std::vector<uint8_t>(32, 8));
  deploy::CommandPacket c;
  c.seq = 5;
  c.q[3] = 0.25f;
  const auto tagged = deploy::encode(c, key);
  ASSERT_EQ(tagged.size(), deploy::kCommandSize + deploy::PacketAuth::kTagSize);
  deploy::CommandPacket out;
  ASSERT_EQ(deploy::decode(tagged.data(), tagged.size(), out, key), deploy::PacketError::kNone);
  EXPECT_EQ(out.seq, 5u);
  EXPECT_EQ(out.q[3], 0.25f);
  EXPECT_EQ(deploy::decode(tagged.data(), tagged.size(), out, other), deploy::PacketError::kMac);
  auto changed = tagged;
  changed[20] ^= 1;  // a changed body under the old tag, whatever its checksum
  EXPECT_EQ(deploy::decode(changed.data(), changed.size(), out, key), deploy::PacketError::kMac);
  const auto untagged = deploy::encode(c);
  EXPECT_EQ(deploy::decode(untagged.data(), untagged.size(), out, key), deploy::PacketError::kSize);
  EXPECT_EQ(deploy::decode(tagged.data(), tagged.size(), out), deploy::PacketError::kSize) << "a receiver without the key";

  deploy::StatePacket st;
  st.tick = 42;
  const auto state = deploy::encode(st, key);
  deploy::StatePacket got;
  ASSERT_EQ(deploy::decode(state.data(), state.size(), got, key), deploy::PacketError::kNone);
  EXPECT_EQ(got.tick, 42u);
  EXPECT_EQ(deploy::decode(state.data(), state.size(), got, other), deploy::PacketError::kMac);
}

TEST(Protocol, AKeyFileThatIsMissingOrShortIsAnInputError) {
  test::ScratchDir dir;
  EXPECT_THROW(deploy::PacketAuth::from_file((dir.path / "none.key").string()), InputError);
  try {
    deploy::PacketAuth::from_file(dir.write("short.key", "12345678"));
    ADD_FAILURE() << "an 8-byte key was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("8 bytes"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(deploy::PacketAuth::from_file(dir.write("good.key", std::string(32, 'k'))).keyed());
}

// Reads the robot's state packets until one satisfies `done` (returned) or `wait` seconds pass
// (the newest one then, if any). Waiting for the expected state, not a fixed time, keeps the
// test right on a busy machine.
std::optional<deploy::StatePacket> wait_for_state(const deploy::UdpSocket& socket, double wait,
                                                   const std::function<bool(const deploy::StatePacket&)>& done,
                                                   const deploy::PacketAuth& auth = {}) {
  std::optional<deploy::StatePacket> newest;
  uint8_t buffer[512];
  const double until = deploy::monotonic_s() + wait;
  while (deploy::monotonic_s() < until) {
    const long n = socket.receive(buffer, sizeof(buffer), 0.01);
    deploy::StatePacket p;
    if (n <= 0 || deploy::decode(buffer, n, p, auth) != deploy::PacketError::kNone) continue;
    newest = p;
    if (done(p)) break;
  }
  return newest;
}

TEST(SimRobotServer, RejectsAndCountsBadCommandsAndGoesLimpWithoutCommands) {
  test::ServedRobot served;
  deploy::UdpSocket client("127.0.0.1", 0);
  const deploy::Endpoint robot = deploy::resolve("127.0.0.1", served.port());
  deploy::CommandPacket good;
  good.mode = static_cast<uint8_t>(RobotMode::kPd);
  good.q = {-0.1f, 0.8f, -1.5f, 0.1f, 0.8f, -1.5f, -0.1f, 1.0f, -1.5f, 0.1f, 1.0f, -1.5f};
  good.kp.fill(20);
  good.kd.fill(0.5f);
  good.seq = 1;
  client.send_to(robot, deploy::encode(good));  // starts the simulation
  ASSERT_TRUE(wait_for_state(client, 5, [](const auto&) { return true; }));

  std::vector<std::vector<uint8_t>> bad;
  bad.push_back({1, 2, 3});                                // short
  auto magic = deploy::encode(good);
  magic[1] ^= 0xFF;
  bad.push_back(magic);                                    // wrong magic
  auto crc = deploy::encode(good);
  crc[40] ^= 1;
  bad.push_back(crc);                                      // bad checksum
  deploy::CommandPacket nan = good;
  nan.seq = 2;
  nan.q[4] = NAN;
  bad.push_back(deploy::encode(nan));                      // NaN
  deploy::CommandPacket gains = good;
  gains.seq = 3;
  gains.kp[0] = 5000;
  bad.push_back(deploy::encode(gains));                    // out of range
  bad.push_back(deploy::encode(good));                     // seq 1 again: stale
  for (const auto& b : bad) client.send_to(robot, b);
  good.seq = 4;
  client.send_to(robot, deploy::encode(good));
  const auto state = wait_for_state(client, 5, [](const auto& p) { return p.command_seq == 4; });
  ASSERT_TRUE(state);
  EXPECT_EQ(state->rejected_commands, 6u);
  EXPECT_EQ(state->command_seq, 4u) << "the valid command after the bad ones was taken";
  EXPECT_EQ(state->mode, static_cast<uint8_t>(RobotMode::kPd));

  const auto later = wait_for_state(client, 5, [](const auto& p) { return p.mode != static_cast<uint8_t>(RobotMode::kPd); });
  ASSERT_TRUE(later);
  EXPECT_EQ(later->mode, static_cast<uint8_t>(RobotMode::kDamping));
  const deploy::SimServerStats stats = served.finish();
  EXPECT_EQ(stats.rejected, 6u);
  EXPECT_EQ(stats.rejected_by_reason.at("stale sequence number"), 1u);
  EXPECT_EQ(stats.rejected_by_reason.at("bad checksum"), 1u);
  EXPECT_EQ(stats.limp_events, 1u);
}

deploy::CommandPacket standing_command(uint32_t seq) {
  deploy::CommandPacket c;
  c.seq = seq;
  c.mode = static_cast<uint8_t>(RobotMode::kPd);
  c.q = {-0.1f, 0.8f, -1.5f, 0.1f, 0.8f, -1.5f, -0.1f, 1.0f, -1.5f, 0.1f, 1.0f, -1.5f};
  c.kp.fill(20);
  c.kd.fill(0.5f);
  return c;
}

TEST(SimRobotServer, BindsToItsFirstClientAndRefusesEveryOtherSender) {
  test::ServedRobot served;
  deploy::UdpSocket first("127.0.0.1", 0), second("127.0.0.1", 0);
  const deploy::Endpoint robot = deploy::resolve("127.0.0.1", served.port());
  first.send_to(robot, deploy::encode(standing_command(1)));
  ASSERT_TRUE(wait_for_state(first, 5, [](const auto&) { return true; }));
  for (uint32_t seq = 100; seq < 110; ++seq) second.send_to(robot, deploy::encode(standing_command(seq)));
  first.send_to(robot, deploy::encode(standing_command(2)));
  const auto state = wait_for_state(first, 5, [](const auto& p) { return p.command_seq == 2; });
  ASSERT_TRUE(state) << "the first client still drives the robot";
  EXPECT_EQ(state->rejected_commands, 10u);
  EXPECT_FALSE(wait_for_state(second, 0.2, [](const auto&) { return true; })) << "no state goes to a foreign sender";
  const deploy::SimServerStats stats = served.finish();
  EXPECT_EQ(stats.rejected_by_reason.at("foreign sender"), 10u);
}

TEST(SimRobotServer, WithAKeyOnlyTaggedCommandsCountAndStatesCarryTheTag) {
  const deploy::PacketAuth key(std::vector<uint8_t>(32, 3)), forged(std::vector<uint8_t>(32, 4));
  test::ServedRobot served(0, key);
  deploy::UdpSocket attacker("127.0.0.1", 0), client("127.0.0.1", 0);
  const deploy::Endpoint robot = deploy::resolve("127.0.0.1", served.port());
  attacker.send_to(robot, deploy::encode(standing_command(1), forged));
  attacker.send_to(robot, deploy::encode(standing_command(2)));
  client.send_to(robot, deploy::encode(standing_command(1), key));  // the first valid sender: the client
  const auto state = wait_for_state(client, 5, [](const auto& p) { return p.command_seq == 1; }, key);
  ASSERT_TRUE(state) << "a tagged command is taken, and its state is tagged";
  EXPECT_EQ(state->rejected_commands, 2u);
  EXPECT_FALSE(wait_for_state(attacker, 0.2, [](const auto&) { return true; }, key)) << "the attacker bound nothing";
  const deploy::SimServerStats stats = served.finish();
  EXPECT_EQ(stats.rejected_by_reason.at("bad MAC"), 1u);
  EXPECT_EQ(stats.rejected_by_reason.at("wrong size"), 1u);
}

TEST(UdpRobot, WithAKeyTakesOnlyTaggedStatesFromTheRobot) {
  const deploy::PacketAuth key(std::vector<uint8_t>(24, 9)), forged(std::vector<uint8_t>(24, 1));
  deploy::UdpSocket fake("127.0.0.1", 0);
  deploy::Endpoint controller;
  std::thread answer([&] {
    uint8_t buffer[512];
    deploy::CommandPacket c;
    const long n = fake.receive(buffer, sizeof(buffer), 2.0, &controller);
    ASSERT_GT(n, 0);
    EXPECT_EQ(deploy::decode(buffer, n, c, key), deploy::PacketError::kNone) << "the controller tags its commands";
    deploy::StatePacket s;
    s.tick = 1;
    fake.send_to(controller, deploy::encode(s, key));
  });
  deploy::UdpRobot robot("udp://127.0.0.1:" + std::to_string(fake.port()), 2.0, key);
  answer.join();
  deploy::StatePacket s;
  s.tick = 5;
  fake.send_to(controller, deploy::encode(s, forged));
  s.tick = 6;
  fake.send_to(controller, deploy::encode(s));
  s.tick = 7;
  fake.send_to(controller, deploy::encode(s, key));
  std::optional<RobotState> newest;
  for (const double until = deploy::monotonic_s() + 5; deploy::monotonic_s() < until && !(newest && newest->tick == 7);)
    if (auto p = robot.poll()) newest = p;
  ASSERT_TRUE(newest);
  EXPECT_EQ(newest->tick, 7u) << "the tagged state after the forged ones";
  EXPECT_EQ(robot.rejected_packets(), 2u);
}

// A host floods the robot's port while a controller drives it: random bytes, truncated and
// corrupted commands, and well-formed commands with stale and future sequence numbers, at
// ~16k packets/s from another address. Nothing crashes, every refused packet is counted by
// reason, none of the flood is executed (the robot takes only the controller's commands),
// and the controller stays up or falls to damping with its reason. Without a key the
// controller connects before the flood (the first valid sender binds the robot); with a key
// the flood starts first, so every packet reaches the decoder and none binds the robot.
// A second host floods the controller's port the same way with state packets: they are
// refused and counted there, since state counts only from the robot's address.
// The controller runs 4 s; FTQUAD_FLOOD_SECONDS sets a longer run (docs/reliability.md: 30 s).
class Flood : public ::testing::TestWithParam<bool> {};

TEST_P(Flood, HostilePacketsAreRefusedCountedAndNeverExecuted) {
  const bool keyed = GetParam();
  const deploy::PacketAuth key = keyed ? deploy::PacketAuth(std::vector<uint8_t>(32, 5)) : deploy::PacketAuth();
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  test::ServedRobot served(0, key);
  std::optional<deploy::UdpRobot> robot;
  if (!keyed) robot.emplace(served.url(), 2.0);
  std::atomic<bool> flooding{true};
  std::atomic<uint64_t> sent{0}, sent_to_controller{0};
  auto state_with_tick = [](uint64_t tick) {
    deploy::StatePacket s;
    s.tick = tick;
    return deploy::encode(s);
  };
  test::Flood to_robot{served.port(), deploy::encode(standing_command(1)), 0,
                       [](uint64_t seq) { return deploy::encode(standing_command(static_cast<uint32_t>(seq))); }};
  std::thread flood([&] { to_robot.run(flooding, sent, 99u); });
  if (keyed) {
    while (sent < 2000) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the flood is on
    robot.emplace(served.url(), 2.0, key);
  }
  deploy::DeployOptions options;
  options.seconds = std::getenv("FTQUAD_FLOOD_SECONDS") ? std::atof(std::getenv("FTQUAD_FLOOD_SECONDS")) : 4;
  deploy::Controller controller(exported.info(), [&](const float* h, float* a) { exported.act(h, a); }, *robot, options);
  // The controller's own port is flooded too: false states from a host that is not the robot.
  test::Flood to_controller{robot->local_port(), state_with_tick(1), 0, state_with_tick};
  std::thread flood_controller([&] { to_controller.run(flooding, sent_to_controller, 7u); });
  const nlohmann::json log = controller.run();
  flooding = false;
  flood.join();
  flood_controller.join();
  const deploy::SimServerStats stats = served.finish();
  uint64_t counted = 0;
  std::cout << sent << " flood packets sent, " << stats.accepted << " commands accepted, " << stats.rejected << " refused:";
  for (const auto& [reason, n] : stats.rejected_by_reason) counted += n, std::cout << " " << reason << " " << n << ",";
  std::cout << " controller " << log["summary"].dump() << "; " << sent_to_controller << " sent to the controller, "
            << robot->rejected_packets() << " refused there\n";
  EXPECT_GT(robot->rejected_packets(), 1000u) << sent_to_controller << " sent";
  EXPECT_LE(robot->rejected_packets(), sent_to_controller.load() + 40u) << "besides the flood, at most a few of the robot's own states (late ones)";
  EXPECT_EQ(counted, stats.rejected) << "every refused packet has its reason";
  EXPECT_GT(stats.rejected, 1000u) << sent << " sent";
  EXPECT_LE(stats.rejected, sent.load()) << "only the flood was refused";
  if (keyed) {
    EXPECT_GT(stats.rejected_by_reason.count("wrong size") + stats.rejected_by_reason.count("bad MAC"), 0u);
  }
  const auto& summary = log["summary"];
  EXPECT_TRUE(summary["survived"].get<bool>() || !summary["safety_reason"].is_null()) << log["events"].dump();
  // A loaded machine may drop some of the controller's datagrams among the flood's; most arrive.
  EXPECT_GT(stats.accepted, log["ticks"].size() / 2) << "the controller kept driving the robot";
  EXPECT_LE(stats.accepted, log["ticks"].size() + 40u) << "only the controller's commands (ticks and its connection's dampings)";
}

INSTANTIATE_TEST_SUITE_P(Reliability, Flood, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "WithAKey" : "WithoutAKey"; });

TEST(UdpRobot, RejectsAndCountsBadStatePackets) {
  deploy::UdpSocket fake("127.0.0.1", 0);
  deploy::Endpoint controller;
  std::thread answer([&] {
    uint8_t buffer[512];
    ASSERT_GT(fake.receive(buffer, sizeof(buffer), 2.0, &controller), 0);
    deploy::StatePacket s;
    s.tick = 1;
    fake.send_to(controller, deploy::encode(s));
  });
  deploy::UdpRobot robot("udp://127.0.0.1:" + std::to_string(fake.port()), 2.0);
  answer.join();
  deploy::StatePacket s;
  s.tick = 5;
  auto nan = s;
  nan.qdot[1] = NAN;
  auto crc = deploy::encode(s);
  crc[30] ^= 2;
  fake.send_to(controller, {9, 9});
  fake.send_to(controller, crc);
  fake.send_to(controller, deploy::encode(nan));
  fake.send_to(controller, deploy::encode(s));
  s.tick = 4;  // older than the last one
  fake.send_to(controller, deploy::encode(s));
  s.tick = 6;  // the last packet: once it is in, every packet before it was judged
  fake.send_to(controller, deploy::encode(s));
  std::vector<uint64_t> ticks;
  for (const double until = deploy::monotonic_s() + 5; deploy::monotonic_s() < until && (ticks.empty() || ticks.back() != 6);)
    if (auto p = robot.poll()) ticks.push_back(p->tick);
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.back(), 6u);
  for (uint64_t t : ticks) EXPECT_TRUE(t == 1 || t == 5 || t == 6) << "tick " << t << " taken";
  EXPECT_EQ(robot.rejected_packets(), 4u);
}

TEST(UdpRobot, BadAddressesAndBusyPortsAreInputErrors) {
  deploy::UdpSocket taken("127.0.0.1", 0);
  EXPECT_THROW(deploy::UdpSocket("127.0.0.1", taken.port()), InputError);
  EXPECT_THROW(deploy::UdpRobot("udp://127.0.0.1:" + std::to_string(taken.port()), 0.3), InputError) << "nobody answers";
  EXPECT_THROW(deploy::UdpRobot("tcp://127.0.0.1:5000"), InputError);
  EXPECT_THROW(deploy::UdpRobot("udp://127.0.0.1:notaport"), InputError);
}

TEST(Controller, ShippedPolicyWalksTheInProcessRobotThroughASoftlock) {
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  deploy::SimRobot sim(test::spec_with({}), {});
  deploy::InProcessRobot robot(sim, exported.info().control_dt);
  deploy::DeployOptions options;
  options.seconds = 8;
  options.realtime = false;
  options.softlocks = {parse_failure_event("--softlock", "FR_thigh@3", FailureKind::kSoftLock, test::spec_with({}).robot)};
  deploy::Controller controller(exported.info(), [&](const float* h, float* a) { exported.act(h, a); }, robot, options);
  const nlohmann::json log = controller.run();
  const auto& summary = log["summary"];
  EXPECT_TRUE(summary["survived"].get<bool>()) << log["events"].dump();
  EXPECT_GT(summary["distance_m"].get<double>(), 1.0) << summary.dump();
  EXPECT_EQ(log["ticks"].size(), 400u);
  ASSERT_TRUE(log["softlocks"][0]["fired"].get<bool>());
  const double center = log["softlocks"][0]["center"].get<double>();
  // A softlock clamps the target only: the PD (kp 20) gives way under the gait's load, 0.2 rad
  // for 4 N m, where a free thigh swings through most of its range.
  EXPECT_LT(std::abs(sim.state().q[1] - center), 0.2) << "the softlocked joint stays near its angle at 3 s";
}

// A free UDP port on 127.0.0.1 (bound and released; nobody else is expected to take it at once).
TEST(DeployCli, LoopbackRunWithASoftlockStaysUpAndWalksForward) {
  test::ScratchDir dir;
  const std::string ts = (dir.path / "policy.ts").string(), log = (dir.path / "deploy.json").string();
  const auto exported = test::ftquad("export --checkpoint " + test::source_path(test::kShippedPolicy) + " --out " + ts);
  ASSERT_EQ(exported.code, 0) << exported.output;
  nlohmann::json j, robot;
  // Two real-time processes on a shared 2-core machine: a run the supervisor stopped for
  // timing (state starved, deadlines missed) says nothing about the stack and is run again,
  // at most twice; any other outcome is judged as it is.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int port = test::free_port();
    test::SimRobotProcess sim(dir, port);
    ASSERT_TRUE(sim.ready());
    const auto r = test::ftquad("deploy --policy " + ts + " --robot udp://127.0.0.1:" + std::to_string(port) +
                                " --seconds 10 --softlock FR_thigh@3 --log " + log);
    ASSERT_TRUE(r.code == 0 || r.code == kExitSafetyStop) << r.output;  // 4: stopped in damping, judged below
    robot = sim.stop();
    j = nlohmann::json::parse(std::ifstream(log));
    const auto reason = j["summary"]["safety_reason"];
    if (reason.is_null() || (reason != "stale_state" && reason != "missed_deadlines")) break;
    std::cerr << "attempt " << attempt + 1 << " stopped by the machine's timing: " << j["events"].dump() << "\n";
  }
  const auto& summary = j["summary"];
  EXPECT_TRUE(summary["survived"].get<bool>()) << j["events"].dump();
  EXPECT_GT(summary["distance_m"].get<double>(), 0.5) << summary.dump();
  EXPECT_EQ(j["ticks"].size(), 500u);
  EXPECT_TRUE(j["softlocks"][0]["fired"].get<bool>());
  EXPECT_EQ(summary["rejected_packets"], 0);
  EXPECT_EQ(summary["robot_rejected_commands"], 0);
  EXPECT_GT(summary["inference_us_p50"].get<double>(), 0);
  EXPECT_GE(robot["accepted_commands"].get<int>(), 500) << robot.dump();
  EXPECT_EQ(robot["rejected_commands"], 0);
}

// A second robot by config alone: the Go1 through rollout, training, export and a loopback
// deploy against its own simulated robot.
TEST(Go1, RunsThroughRolloutTrainingExportAndALoopbackDeployByConfigAlone) {
  test::ScratchDir dir;
  const std::string config = test::source_path("configs/train/go1/failure_jt_cnn.yaml");
  const std::string rollout = (dir.path / "rollout.json").string(), run = (dir.path / "run").string();
  const auto rolled = test::ftquad("rollout --config " + config + " --controller stand --seconds 2 --out " + rollout);
  ASSERT_EQ(rolled.code, 0) << rolled.output;
  const auto r = nlohmann::json::parse(std::ifstream(rollout));
  EXPECT_EQ(r["ended"], "none") << "the Go1 stands in its default pose";
  EXPECT_EQ(r["steps"].size(), 100u);
  EXPECT_LT(r["steps"].back()["base_height"].get<double>(), 0.36) << "it settled from its spawn height";

  const auto trained = test::ftquad("train --config " + config + " --run-dir " + run + " --frames 1024 --envs 16 --threads 1 " +
                                    "--set ppo.steps_per_env=8 --set train.eval.every=0 --set train.progress=off");
  ASSERT_EQ(trained.code, 0) << trained.output;
  const std::string ts = (dir.path / "policy.ts").string();
  const auto exported = test::ftquad("export --checkpoint " + run + "/policy.pt --out " + ts);
  ASSERT_EQ(exported.code, 0) << exported.output;
  const deploy::DeployInfo info = deploy::ExportedPolicy(ts).info();
  EXPECT_DOUBLE_EQ(info.torque_limits[2], 35.55) << "the Go1's calf motor";
  EXPECT_DOUBLE_EQ(info.joint_lower[2], -2.818) << "the Go1's calf range";

  const int port = test::free_port();
  test::SimRobotProcess sim(dir, port, {"--config", config});
  ASSERT_TRUE(sim.ready());
  const auto deployed = test::ftquad("deploy --policy " + ts + " --robot udp://127.0.0.1:" + std::to_string(port) + " --seconds 3");
  // A policy of 1024 frames may fall and end in damping (exit 4); the plumbing is what is checked.
  ASSERT_TRUE(deployed.code == 0 || deployed.code == kExitSafetyStop) << deployed.output;
  const auto robot = sim.stop();
  EXPECT_GT(robot["accepted_commands"].get<int>(), 0) << robot.dump();
  EXPECT_EQ(robot["rejected_commands"], 0) << robot.dump();
}

TEST(DeployCli, BadInputIsOneMessageAndExitCode2) {
  test::ScratchDir dir;
  const std::string ts = (dir.path / "policy.ts").string();
  const std::string pt = test::source_path(test::kShippedPolicy);
  auto missing = test::ftquad("export --checkpoint " + (dir.path / "none.pt").string() + " --out " + ts);
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_FALSE(std::filesystem::exists(ts));
  deploy::export_policy(pt, ts);

  const int port = test::free_port();
  const auto silent = test::ftquad("deploy --policy " + ts + " --robot udp://127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(silent.code, 2);
  EXPECT_NE(silent.output.find("no valid state from the robot at udp://127.0.0.1:" + std::to_string(port)), std::string::npos) << silent.output;
  const auto not_ts = test::ftquad("deploy --policy " + pt + " --robot sim");
  EXPECT_EQ(not_ts.code, 2);
  EXPECT_NE(not_ts.output.find("not an ftquad policy export"), std::string::npos) << not_ts.output;
  const auto joint = test::ftquad("deploy --policy " + ts + " --robot sim --softlock FR_knee@3");
  EXPECT_EQ(joint.code, 2);
  EXPECT_NE(joint.output.find("FR_knee"), std::string::npos) << joint.output;
  const auto short_key = test::ftquad("simrobot --port " + std::to_string(port) + " --key-file " + dir.write("k", "abc"));
  EXPECT_EQ(short_key.code, 2);
  EXPECT_NE(short_key.output.find("--key-file"), std::string::npos) << short_key.output;
  const auto sim_key = test::ftquad("deploy --policy " + ts + " --robot sim --key-file " + dir.write("k32", std::string(32, 'k')));
  EXPECT_EQ(sim_key.code, 2);
  EXPECT_NE(sim_key.output.find("--key-file"), std::string::npos) << sim_key.output;

  deploy::UdpSocket taken("127.0.0.1", 0);
  const auto busy = test::ftquad("simrobot --port " + std::to_string(taken.port()));
  EXPECT_EQ(busy.code, 2);
  EXPECT_NE(busy.output.find("in use"), std::string::npos) << busy.output;

  const auto bad_history = test::ftquad("infer --policy " + ts + " --history " + dir.write("h.json", "{\"history\": [[1, 2]]}"));
  EXPECT_EQ(bad_history.code, 2);
  EXPECT_NE(bad_history.output.find("must hold"), std::string::npos) << bad_history.output;
}

// ONNX beside TorchScript: onnxruntime-node (from the npm registry; scripts/setup.sh
// installs it into the build folder) gives `ftquad infer`'s actions on random histories,
// for the shipped CNN student and a TCN student.
TEST(ExportOnnx, AnOnnxRuntimeGivesTheActionsOfInfer) {
  const std::string modules = std::string(FTQUAD_BUILD_DIR) + "/npm/node_modules";
  if (!std::filesystem::exists(modules + "/onnxruntime-node") || std::system("node --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "node or onnxruntime-node missing (scripts/setup.sh installs them)";
  test::ScratchDir dir;
  const std::string run = (dir.path / "tcn").string();
  const auto trained = test::ftquad("train --config " + test::source_path("configs/train/failure_jt_tcn.yaml") + " --run-dir " + run +
                                    " --frames 512 --envs 16 --threads 1 --set ppo.steps_per_env=8 --set train.eval.every=0 --set train.progress=off");
  ASSERT_EQ(trained.code, 0) << trained.output;
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0, 1);
  nlohmann::json histories = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) {
    nlohmann::json h = nlohmann::json::array();
    for (int t = 0; t < 50; ++t) {
      std::vector<float> o(kObsDim);
      for (auto& v : o) v = normal(rng);
      h.push_back(o);
    }
    histories.push_back(h);
  }
  const std::string all = dir.write("histories.json", histories.dump());
  for (const std::string& checkpoint : {test::source_path(test::kShippedPolicy), run + "/policy.pt"}) {
    const std::string ts = (dir.path / "p.ts").string(), onnx = (dir.path / "p.onnx").string();
    ASSERT_EQ(test::ftquad("export --checkpoint " + checkpoint + " --out " + ts).code, 0);
    const auto exported = test::ftquad("export --format onnx --checkpoint " + checkpoint + " --out " + onnx);
    ASSERT_EQ(exported.code, 0) << exported.output;
    const auto ran = test::ftquad_command("{ NODE_PATH=" + modules + " node " + test::source_path("tests/onnx_run.js") + " " + onnx + " " +
                                          all + " 2> /dev/null; }");
    ASSERT_EQ(ran.code, 0) << ran.output;
    const auto actions = nlohmann::json::parse(ran.output);
    for (size_t k = 0; k < histories.size(); ++k) {
      const std::string one = dir.write("h.json", nlohmann::json({{"history", histories[k]}}).dump());
      const auto inferred = test::ftquad("infer --policy " + ts + " --history " + one + " --json");
      ASSERT_EQ(inferred.code, 0) << inferred.output;
      const auto expected = nlohmann::json::parse(inferred.output)["actions"];
      ASSERT_EQ(actions[k].size(), expected.size());
      for (size_t j = 0; j < expected.size(); ++j)
        EXPECT_NEAR(actions[k][j].get<double>(), expected[j].get<double>(), 1e-5) << checkpoint << " history " << k << " action " << j;
    }
  }
}

TEST(DeployCli, InferPrintsTheExportsActions) {
  test::ScratchDir dir;
  const std::string ts = test::exported_shipped_policy(dir);
  nlohmann::json history = nlohmann::json::array();
  torch::manual_seed(11);
  const auto h = torch::randn({50, kObsDim});
  for (int k = 0; k < 50; ++k) {
    std::vector<float> row(h[k].data_ptr<float>(), h[k].data_ptr<float>() + kObsDim);
    history.push_back(row);
  }
  const auto r = test::ftquad("infer --json --policy " + ts + " --history " + dir.write("h.json", nlohmann::json({{"history", history}}).dump()));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto actions = nlohmann::json::parse(r.output)["actions"];
  ASSERT_EQ(actions.size(), 12u);
  deploy::ExportedPolicy p(ts);
  std::vector<float> expected(kNumJoints);
  p.act(h.contiguous().data_ptr<float>(), expected.data());
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(actions[j].get<double>(), expected[j], 1e-6);
}

TEST(PlayCli, RecordsAnMp4WithNoDisplayUnderXvfb) {
  if (std::system("command -v xvfb-run > /dev/null && command -v ffprobe > /dev/null") != 0)
    GTEST_SKIP() << "xvfb-run or ffprobe missing (scripts/setup.sh installs them)";
  test::ScratchDir dir;
  const std::string video = (dir.path / "walk.mp4").string();
  const std::string play = "play --checkpoint " + test::source_path(test::kShippedPolicy) + " --seconds 1 --lock FR_thigh@0.5 --size 320 --headless";
  EXPECT_EQ(test::ftquad(play).code, 2) << "--headless without --video";
  const int status = std::system(("xvfb-run -a " + std::string(FTQUAD_BINARY) + " " + play + " --video " + video + " > /dev/null 2>&1").c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const std::string frames = (dir.path / "frames").string();
  ASSERT_EQ(std::system(("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width "
                         "-of default=nw=1 " + video + " > " + frames).c_str()), 0);
  std::ifstream in(frames);
  const std::string probe(std::istreambuf_iterator<char>(in), {});
  EXPECT_NE(probe.find("width=320"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=50"), std::string::npos) << probe;
  EXPECT_FALSE(std::filesystem::exists(video + ".tmp.mp4"));
}

const std::string kCommandPolicy = "results/failure_jt_cnn_commands/policy.pt";

// `play --keys` steers the shipped command policy: "w:2,q:2,space:1" asks 0.25 m/s, then
// adds a yaw rate of 0.5 rad/s, then stops; the logged states show the commands, the yaw
// turning the asked way while Q's command holds, and in a video. Bad keys and a gamepad
// that is not there are one message, exit 2.
TEST(PlayCli, ScriptedKeysTurnTheCommandPolicyAsTheLogShows) {
  if (std::system("command -v xvfb-run > /dev/null") != 0) GTEST_SKIP() << "xvfb-run missing (scripts/setup.sh installs it)";
  if (!std::filesystem::exists(test::source_path(kCommandPolicy))) GTEST_SKIP() << kCommandPolicy << " is not shipped";
  test::ScratchDir dir;
  const std::string log = (dir.path / "play.json").string(), video = (dir.path / "turn.mp4").string();
  const std::string play = "xvfb-run -a " + std::string(FTQUAD_BINARY) + " play --checkpoint " + test::source_path(kCommandPolicy) +
                           " --set failure.enabled=false --size 320 --headless --video " + video;
  const auto r = test::ftquad_command(play + " --keys w:2,q:2,space:1 --log " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto steps = nlohmann::json::parse(std::ifstream(log))["steps"];
  ASSERT_EQ(steps.size(), 250u);  // the script's 5 s
  auto at = [&](double t) { return steps[static_cast<size_t>(std::lround(t / 0.02)) - 1]; };
  EXPECT_EQ(at(1.0)["command"], nlohmann::json({0.25, 0.0, 0.0}));
  EXPECT_EQ(at(3.0)["command"], nlohmann::json({0.25, 0.0, 0.5}));
  EXPECT_EQ(at(4.5)["command"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_EQ(steps.back()["fell"], 0);
  const double turned = std::remainder(at(4.0)["yaw"].get<double>() - at(2.2)["yaw"].get<double>(), 2 * M_PI);
  EXPECT_GT(turned, 0.25 * 0.5 * 1.8) << "asked 0.5 rad/s for 1.8 s";  // at least a quarter of what was asked
  EXPECT_TRUE(std::filesystem::exists(video));
  const auto bad_key = test::ftquad_command(play + " --keys w:1,x:1");
  EXPECT_EQ(bad_key.code, 2);
  EXPECT_NE(bad_key.output.find("unknown key 'x'"), std::string::npos) << bad_key.output;
  const auto no_pad = test::ftquad_command(play + " --gamepad 7 --seconds 1");
  EXPECT_EQ(no_pad.code, 2);
  EXPECT_NE(no_pad.output.find("--gamepad 7"), std::string::npos) << no_pad.output;
  EXPECT_FALSE(std::filesystem::exists(log + ".tmp"));
}

// A zero command holds the shipped command policy within 0.3 m of where it started over 10 s.
TEST(PlayCli, AZeroCommandKeepsTheCommandPolicyInPlace) {
  if (std::system("command -v xvfb-run > /dev/null") != 0) GTEST_SKIP() << "xvfb-run missing (scripts/setup.sh installs it)";
  if (!std::filesystem::exists(test::source_path(kCommandPolicy))) GTEST_SKIP() << kCommandPolicy << " is not shipped";
  test::ScratchDir dir;
  const std::string log = (dir.path / "stand.json").string();
  const auto r = test::ftquad_command("xvfb-run -a " + std::string(FTQUAD_BINARY) + " play --checkpoint " + test::source_path(kCommandPolicy) +
                                      " --set failure.enabled=false --size 320 --headless --video " + (dir.path / "s.mp4").string() +
                                      " --keys space:10 --log " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto steps = nlohmann::json::parse(std::ifstream(log))["steps"];
  ASSERT_EQ(steps.size(), 500u);
  const auto& first = steps.front();
  double farthest = 0;
  for (const auto& s : steps)
    farthest = std::max(farthest, std::hypot(s["x"].get<double>() - first["x"].get<double>(), s["y"].get<double>() - first["y"].get<double>()));
  EXPECT_LE(farthest, 0.3);
  EXPECT_EQ(steps.back()["fell"], 0);
}

TEST(History, JsonHistoriesAreReadOldestFirstAndOnlyAsFiniteFloats) {
  using deploy::parse_history;
  EXPECT_EQ(parse_history("{\"history\": [[1, 2], [3, -4.5]]}", "h", 2, 2), (std::vector<float>{1, 2, 3, -4.5f}));
  // 1e300 is valid JSON but no float: it would reach the policy as infinity.
  for (const char* bad : {"{\"history\": [[1e300, 0], [0, 0]]}", "{\"history\": [[1, 2]]}", "{\"history\": [[1, 2], [3]]}",
                          "{\"history\": [[1, 2], [3, \"4\"]]}", "[[1, 2], [3, 4]]", "{\"history\": [[1, 2], [3, 4]"})
    EXPECT_THROW(parse_history(bad, "h", 2, 2), InputError) << bad;
}

}  // namespace
}  // namespace ftquad
