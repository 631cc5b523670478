// Steering a deployed command policy: the key steps and stick scaling play and deploy share,
// the UDP velocity packet, the command sources (terminal keys, UDP, the A1's remote) in the
// controller and their stale state as a zero command the supervisor reports (`deploy`'s
// command options from the command line: tests/cli/test_steering_cli.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/control/command_source.h"
#include "ftquad/deploy/control/controller.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::VelocityPacket;

CommandSpec trained_ranges() { return test::spec_with({}, "configs/train/failure_jt_cnn_commands.yaml").task.commands; }

TEST(Steering, KeysStepAndSticksScaleIntoTheTrainedRanges) {
  const CommandSpec r = trained_ranges();  // vx [-0.5, 1], vy [-0.3, 0.3], yaw rate [-1, 1]
  Command c{};
  c = steer(r, c, Steer::kFaster);
  c = steer(r, c, Steer::kTurnLeft);
  c = steer(r, c, Steer::kRight);
  EXPECT_EQ(c, (Command{0.25, -0.1, 0.5}));
  for (int k = 0; k < 10; ++k) c = steer(r, c, Steer::kFaster);
  EXPECT_EQ(c[0], 1.0) << "clamped to the range";
  EXPECT_EQ(steer(r, c, Steer::kStop), (Command{0, 0, 0}));
  EXPECT_EQ(stick_command(r, 1, 1, -1), (Command{1.0, 0.3, -1.0}));
  EXPECT_EQ(stick_command(r, -1, -0.5, 0.5), (Command{-0.5, -0.15, 0.5}));
  EXPECT_EQ(stick_command(r, 0.05, -0.09, std::nan("")), (Command{0, 0, 0})) << "dead zone; a non-finite stick is 0";
}

// The velocity packet: 27 bytes, its fields where docs/deploy.md says, and each kind of
// damage refused under its own reason.
TEST(VelocityPacket, HasItsDocumentedBytesAndRefusesMalformedPackets) {
  VelocityPacket p;
  p.seq = 7;
  p.vx = 0.5f, p.vy = -0.25f, p.yaw_rate = 1.0f;
  const std::vector<uint8_t> b = deploy::encode(p);
  ASSERT_EQ(b.size(), 27u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "FTQV");
  float vy = 0;
  std::memcpy(&vy, b.data() + 15, 4);
  EXPECT_EQ(vy, -0.25f);
  EXPECT_EQ(b[10], 1) << "mode walk";
  VelocityPacket back;
  ASSERT_EQ(deploy::decode(b.data(), b.size(), back), deploy::PacketError::kNone);
  EXPECT_EQ(back.seq, 7u);
  EXPECT_EQ(back.yaw_rate, 1.0f);

  auto error = [](std::vector<uint8_t> bytes) {
    VelocityPacket out;
    return deploy::decode(bytes.data(), bytes.size(), out);
  };
  EXPECT_EQ(error({b.begin(), b.end() - 1}), deploy::PacketError::kSize);
  std::vector<uint8_t> flipped = b;
  flipped[12] ^= 0x40;
  EXPECT_EQ(error(flipped), deploy::PacketError::kChecksum);
  EXPECT_EQ(error(deploy::encode(deploy::CommandPacket{})), deploy::PacketError::kSize)
      << "a robot command is no velocity";
  VelocityPacket bad = p;
  bad.vx = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(error(deploy::encode(bad)), deploy::PacketError::kNotFinite);
  bad = p;
  bad.mode = 2;
  EXPECT_EQ(error(deploy::encode(bad)), deploy::PacketError::kMode);
  const deploy::PacketAuth key(std::vector<uint8_t>(32, 7));
  EXPECT_EQ(error(deploy::encode(p, key)), deploy::PacketError::kSize) << "a tagged packet where none is expected";
  const std::vector<uint8_t> tagged = deploy::encode(p, key);
  EXPECT_EQ(deploy::decode(tagged.data(), tagged.size(), back, key), deploy::PacketError::kNone);
  EXPECT_EQ(deploy::decode(b.data(), b.size(), back, key), deploy::PacketError::kSize);
}

// A controller for a command policy whose actions are zero, against a robot that always
// reports the default pose.
struct SteeredController {
  explicit SteeredController(deploy::CommandSource& source)
      : info(deploy::deploy_info(test::config_with({}, "configs/train/failure_jt_cnn_commands.yaml"))) {
    deploy::DeployOptions options;
    options.startup_s = 0;
    options.realtime = false;
    options.command = &source;
    controller.emplace(
        info, [](const float*, float* a) { std::fill(a, a + kNumJoints, 0.0f); }, robot, options);
    state.q = info.default_pose;
    state.contacts.fill(true);
  }
  // One tick with a fresh state; the command o_t carries.
  Command tick() {
    ++state.tick;
    controller->tick(state, false);
    EXPECT_EQ(controller->phase(), deploy::Phase::kPolicy);
    const float* o = controller->observation() + kObsDim;
    return {o[0], o[1], o[2]};
  }
  std::vector<std::string> reports() const {
    std::vector<std::string> r;
    for (const auto& e : controller->command_events()) r.push_back(e.reason);
    return r;
  }
  deploy::DeployInfo info;
  test::ScriptedRobot robot;
  deploy::RobotState state;
  std::optional<deploy::Controller> controller;
};

Command as_floats(double vx, double vy, double wz) {
  return {static_cast<float>(vx), static_cast<float>(vy), static_cast<float>(wz)};
}

// Loopback: the packets' commands reach o_t; malformed, stale-sequence, out-of-range and
// foreign packets are refused and counted by reason and change nothing; a stop packet asks
// zero; after the timeout the command is zero and the supervisor reports it, and then any
// sender may take over.
TEST(CommandSource, UdpPacketsSteerTheControllerAndMalformedOnesAreRefusedAndCounted) {
  deploy::UdpCommands source(trained_ranges(), "127.0.0.1", 0, 0.2);
  SteeredController c(source);
  deploy::UdpSocket driver("127.0.0.1", 0), other("127.0.0.1", 0);
  const deploy::Endpoint to = deploy::resolve("127.0.0.1", source.port());
  auto packet = [](uint32_t seq, float vx, float vy, float wz, uint8_t mode = 1) {
    VelocityPacket p;
    p.seq = seq, p.mode = mode, p.vx = vx, p.vy = vy, p.yaw_rate = wz;
    return deploy::encode(p);
  };
  EXPECT_EQ(c.tick(), (Command{0, 0, 0})) << "nothing sent yet";
  EXPECT_EQ(c.reports(), std::vector<std::string>{"stale_command"});

  driver.send_to(to, packet(1, 0.5f, 0.1f, -0.3f));
  EXPECT_EQ(c.tick(), as_floats(0.5f, 0.1f, -0.3f));
  EXPECT_EQ(c.reports(), (std::vector<std::string>{"stale_command", "command_resumed"}));

  std::vector<uint8_t> corrupt = packet(2, 0.9f, 0, 0);
  corrupt[12] ^= 1;
  driver.send_to(to, corrupt);
  driver.send_to(to, {corrupt.begin(), corrupt.begin() + 20});
  driver.send_to(to, packet(1, 0.9f, 0, 0));     // not above the last seq
  driver.send_to(to, packet(3, 2.0f, 0, 0));     // vx beyond [-0.5, 1]
  driver.send_to(to, packet(4, 0.9f, 0, 0, 5));  // no such mode
  other.send_to(to, packet(9, 0.9f, 0, 0));      // not the client
  for (int k = 0; k < 3; ++k) EXPECT_EQ(c.tick(), as_floats(0.5f, 0.1f, -0.3f));
  EXPECT_EQ(source.rejected(), 6);
  const auto reasons = source.log()["rejected_by_reason"];
  for (const char* r : {"bad checksum", "wrong size", "old seq", "out of range", "unknown mode", "foreign sender"})
    EXPECT_EQ(reasons.value(r, 0), 1) << r << " in " << reasons.dump();

  driver.send_to(to, packet(5, 0.8f, 0, 0.5f, 0));  // stop, whatever the values
  EXPECT_EQ(c.tick(), (Command{0, 0, 0}));
  driver.send_to(to, packet(6, -0.25f, 0, 1.0f));
  EXPECT_EQ(c.tick(), as_floats(-0.25f, 0, 1.0f));
  for (int k = 0; k < 10; ++k) c.tick();  // 0.2 s: not yet stale
  EXPECT_EQ(c.tick(), (Command{0, 0, 0})) << "past the timeout";
  EXPECT_EQ(c.reports().back(), "stale_command");
  EXPECT_FALSE(c.controller->events().size()) << "a stale command stops nothing";
  other.send_to(to, packet(1, 0.25f, 0, 0));  // a new sender, its seq from 1
  EXPECT_EQ(c.tick(), as_floats(0.25f, 0, 0));
  EXPECT_EQ(source.accepted(), 4);
}

// The terminal's keys through a pipe: letters, an arrow key split across two reads, and the
// end of the input, after which the command is zero.
TEST(CommandSource, TerminalKeysStepTheCommandAndTheEndOfInputIsStale) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  deploy::TerminalKeys keys(trained_ranges(), fds[0]);
  auto type = [&](const std::string& s) {
    ASSERT_EQ(write(fds[1], s.data(), s.size()), static_cast<ssize_t>(s.size()));
  };
  EXPECT_EQ(keys.poll(0, nullptr), (Command{0, 0, 0}));
  type("wwq");
  EXPECT_EQ(keys.poll(0.02, nullptr), (Command{0.5, 0, 0.5}));
  type("\x1b[");
  EXPECT_EQ(keys.poll(0.04, nullptr), (Command{0.5, 0, 0.5}));
  type("BxA");  // Down (the rest of the escape), an unbound x, then a lone A: left
  EXPECT_EQ(keys.poll(0.06, nullptr), (Command{0.25, 0.1, 0.5}));
  type(" e");
  EXPECT_EQ(keys.poll(0.08, nullptr), (Command{0, 0, -0.5}));
  close(fds[1]);
  EXPECT_EQ(keys.poll(0.1, nullptr), std::nullopt);
  EXPECT_EQ(keys.log()["keys"], 7);
  close(fds[0]);
}

TEST(CommandSource, TheRemotesSticksScaleIntoTheRangesAndGoStaleWithoutStates) {
  deploy::RemoteSticks remote(trained_ranges(), 0.1);
  EXPECT_EQ(remote.poll(0, nullptr), std::nullopt) << "no state yet";
  deploy::RobotState s;
  s.remote = deploy::a1::Remote{};
  s.remote->ly = 1.0f;   // forward: vx max
  s.remote->lx = 1.0f;   // right: vy min
  s.remote->rx = 0.05f;  // inside the dead zone
  EXPECT_EQ(remote.poll(0.02, &s), (Command{1.0, -0.3, 0}));
  s.remote->ly = -0.5f;
  s.remote->lx = 0;
  s.remote->rx = -1.0f;  // left: turn left
  EXPECT_EQ(remote.poll(0.04, &s), (Command{-0.25, 0, 1.0}));
  EXPECT_EQ(remote.poll(0.13, nullptr), (Command{-0.25, 0, 1.0})) << "within the timeout";
  EXPECT_EQ(remote.poll(0.16, nullptr), std::nullopt);
  deploy::RobotState none;  // a state without a remote keeps it stale
  EXPECT_EQ(remote.poll(0.18, &none), std::nullopt);
}

TEST(CommandSource, RangesMayNarrowTheTrainedOnesOnly) {
  const CommandSpec t = trained_ranges();
  CommandSpec w = t;
  w.vx = {-0.2, 0.3};
  EXPECT_NO_THROW(deploy::check_command_ranges(t, w));
  w.vx = {0.3, -0.2};
  EXPECT_THROW(deploy::check_command_ranges(t, w), InputError);
  w.vx = t.vx;
  w.yaw_rate = {-1.5, 1.0};
  EXPECT_THROW(deploy::check_command_ranges(t, w), InputError);
}

}  // namespace
}  // namespace ftquad
