// Steering a deployed command policy: the key steps and stick scaling play and deploy share,
// the UDP velocity packet, the command sources (terminal keys, UDP, the A1's remote) in the
// controller, their stale state as a zero command the supervisor reports, and `deploy`'s
// command options from the command line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/command_source.h"
#include "ftquad/deploy/controller.h"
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

// Whether a UDP socket is bound to `port` on this machine (/proc/net/udp: local address
// as HEXIP:HEXPORT in the second column), so a test can wait for a process to listen
// without taking the port itself.
bool udp_port_bound(int port) {
  std::ifstream in("/proc/net/udp");
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string slot, local;
    fields >> slot >> local;
    const size_t colon = local.find(':');
    if (colon != std::string::npos && std::stoi(local.substr(colon + 1), nullptr, 16) == port) return true;
  }
  return false;
}

// A real-time run on the shared 2-core machine that the supervisor stopped for timing (state
// starved, deadlines missed) says nothing about the commands: it is run again, at most
// twice. Returns the last run and its log.
std::pair<test::CliRun, nlohmann::json> run_deploy(const std::function<test::CliRun()>& run, const std::string& log) {
  test::CliRun r;
  nlohmann::json j;
  for (int attempt = 0; attempt < 3; ++attempt) {
    r = run();
    j = nlohmann::json::parse(std::ifstream(log), nullptr, false);
    const auto reason = j.is_discarded() ? nlohmann::json() : j["summary"]["safety_reason"];
    if (reason != "stale_state" && reason != "missed_deadlines") break;
    std::cerr << "attempt " << attempt + 1 << " stopped by the machine's timing: " << j["events"].dump() << "\n";
  }
  return {r, j};
}

// `deploy --robot sim --command-udp` follows the packets a driver sends it at 100 Hz once
// it listens: a first command, then a second, with a malformed packet (carrying vx 0.9)
// every tenth; then the driver stops. The run must show only commands that were sent, the second after the
// first, a zero command after the driver stopped with the supervisor's report, and every
// malformed packet refused and counted.
TEST(DeployCli, FollowsUdpCommandPacketsAndRefusesAndCountsMalformedOnes) {
  test::ScratchDir dir;
  const std::string ts = test::exported_standing_command_policy(dir), log = (dir.path / "deploy.json").string();
  long malformed = 0;
  auto drive = [&] {
    const int port = test::free_port();
    auto run = std::async(std::launch::async, [&] {
      return test::ftquad("deploy --policy " + ts + " --robot sim --command-udp 127.0.0.1:" + std::to_string(port) +
                          " --seconds 9 --startup 0.5 --command-timeout 0.3 --log " + log);
    });
    // From the moment deploy has bound its port: the first command for 2 s, the second for 3 s.
    for (int k = 0; k < 600 && !udp_port_bound(port); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    deploy::UdpSocket driver("127.0.0.1", 0);
    const deploy::Endpoint to = deploy::resolve("127.0.0.1", port);
    const auto start = std::chrono::steady_clock::now();
    malformed = 0;
    for (uint32_t seq = 1;; ++seq) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (s > 5) break;
      VelocityPacket p;
      p.seq = seq;
      p.vx = s < 2 ? 0.4f : 0.8f;
      p.yaw_rate = s < 2 ? 0.2f : -0.5f;
      std::vector<uint8_t> bytes = deploy::encode(p);
      if (seq % 10 == 0) {
        p.vx = 0.9f;
        bytes = deploy::encode(p);
        bytes[seq % 20 == 0 ? 11 : 20] ^= 0x10;  // a checksum that does not match
        ++malformed;
      }
      driver.send_to(to, bytes);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return run.get();
  };
  const auto [r, j] = run_deploy(drive, log);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json first = {0.4f, 0.0, 0.2f}, second = {0.8f, 0.0, -0.5f}, zero = {0.0, 0.0, 0.0};
  long second_at = -1, last_sent = -1;
  const auto& ticks = j["ticks"];
  for (size_t k = 0; k < ticks.size(); ++k) {
    if (ticks[k]["phase"] != "policy") continue;
    const auto& c = ticks[k]["command"];
    ASSERT_TRUE(c == first || c == second || c == zero) << "tick " << k << ": " << c.dump();
    if (c == second && second_at < 0) second_at = static_cast<long>(k);
    if (c == first) {
      EXPECT_LT(second_at, 0) << "the first command after the second, tick " << k;
    }
    if (c != zero) last_sent = static_cast<long>(k);
  }
  ASSERT_GE(second_at, 0) << "the second command never reached the controller";
  ASSERT_LT(last_sent + 1, static_cast<long>(ticks.size()));
  EXPECT_EQ(ticks.back()["command"], zero) << "the driver stopped: stand";
  EXPECT_GE(j["summary"]["stale_commands"].get<int>(), 1) << j["command_events"].dump();
  EXPECT_EQ(j["command_events"].back()["reason"], "stale_command");
  EXPECT_GT(j["command_events"].back()["t"].get<double>(), ticks[last_sent]["t"].get<double>())
      << "reported when the driver stopped";
  EXPECT_TRUE(j["summary"]["survived"].get<bool>()) << j["events"].dump();
  const auto& source = j["command_source"];
  EXPECT_GT(source["accepted_packets"].get<long>(), 0);
  EXPECT_GT(source["rejected_packets"].get<long>(), 0);
  EXPECT_LE(source["rejected_packets"].get<long>(), malformed);
  EXPECT_EQ(source["rejected_packets"], source["rejected_by_reason"].value("bad checksum", 0)) << source.dump();
  EXPECT_NE(r.output.find("safety: stale_command"), std::string::npos) << r.output;
}

// The terminal's keys from a pipe, and the A1's remote in a dry run (the simulated A1's
// sticks rest at 0): each steers the run, and its log names the source.
TEST(DeployCli, TheKeyboardAndTheRemoteSteerARun) {
  test::ScratchDir dir;
  const std::string ts = test::exported_standing_command_policy(dir), log = (dir.path / "keys.json").string();
  const auto [keys, j] = run_deploy(
      [&] {
        // After W W D, an unbound x every 0.2 s keeps the input open until deploy is gone.
        return test::ftquad_command("(printf wwd; while printf x 2> /dev/null; do sleep 0.2; done) | " +
                                    std::string(FTQUAD_BINARY) + " deploy --policy " + ts +
                                    " --robot sim --keyboard --seconds 2 --startup 0.2 --log " + log);
      },
      log);
  ASSERT_EQ(keys.code, 0) << keys.output;
  EXPECT_EQ(j["summary"]["command_source"], "keyboard");
  EXPECT_EQ(j["ticks"].back()["command"], nlohmann::json({0.5, -0.1, 0.0}));
  EXPECT_EQ(j["summary"]["stale_commands"], 0);

  const std::string a1_log = (dir.path / "a1.json").string();
  const auto [remote, a] = run_deploy(
      [&] {
        return test::ftquad("deploy --policy " + ts +
                            " --robot unitree-a1://127.0.0.1 --dry-run --remote --seconds 2 --startup 0.2 --log " +
                            a1_log);
      },
      a1_log);
  ASSERT_EQ(remote.code, 0) << remote.output;
  EXPECT_EQ(a["summary"]["command_source"], "remote");
  EXPECT_EQ(a["summary"]["stale_commands"], 0);
  EXPECT_EQ(a["ticks"].back()["command"], nlohmann::json({0.0, 0.0, 0.0}));
}

// Bad command options: one message, exit 2, before any robot is reached.
TEST(DeployCli, BadCommandOptionsAreOneMessageAndExitCode2) {
  test::ScratchDir dir;
  const std::string steered = test::exported_standing_command_policy(dir), plain = test::exported_shipped_policy(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--policy " + steered, "no command source"},
      {"--policy " + plain + " --command-udp 17001", "takes no velocity command"},
      {"--policy " + steered + " --command-udp 17001 --vx-range=1:-1", "MIN must not exceed MAX"},
      {"--policy " + steered + " --command-udp 17001 --yaw-rate-range=-2:1", "beyond the policy's trained range"},
      {"--policy " + steered + " --command-udp 17001 --vy-range=fast", "--vy-range 'fast'"},
      {"--policy " + steered + " --gamepad 7", "--gamepad 7"},
      {"--policy " + steered + " --remote", "--remote"},
      {"--policy " + steered + " --keyboard --command-udp 17001", "one command source"},
      {"--policy " + steered + " --command-udp 99999", "--command-udp '99999'"},
      {"--policy " + steered + " --command-udp 17001 --command-timeout 0", "--command-timeout"},
  };
  for (const auto& [args, message] : cases) {
    const test::CliRun r = test::ftquad("deploy --robot sim --seconds 1 " + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
  }
}

}  // namespace
}  // namespace ftquad
