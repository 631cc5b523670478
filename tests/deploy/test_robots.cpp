// Deployment: the simulated robot's server and the UDP robot, their refusals, and a
// flood of hostile packets.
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
  bad.push_back({1, 2, 3});  // short
  auto magic = deploy::encode(good);
  magic[1] ^= 0xFF;
  bad.push_back(magic);  // wrong magic
  auto crc = deploy::encode(good);
  crc[40] ^= 1;
  bad.push_back(crc);  // bad checksum
  deploy::CommandPacket nan = good;
  nan.seq = 2;
  nan.q[4] = NAN;
  bad.push_back(deploy::encode(nan));  // NaN
  deploy::CommandPacket gains = good;
  gains.seq = 3;
  gains.kp[0] = 5000;
  bad.push_back(deploy::encode(gains));  // out of range
  bad.push_back(deploy::encode(good));   // seq 1 again: stale
  for (const auto& b : bad) client.send_to(robot, b);
  good.seq = 4;
  client.send_to(robot, deploy::encode(good));
  const auto state = wait_for_state(client, 5, [](const auto& p) { return p.command_seq == 4; });
  ASSERT_TRUE(state);
  EXPECT_EQ(state->rejected_commands, 6u);
  EXPECT_EQ(state->command_seq, 4u) << "the valid command after the bad ones was taken";
  EXPECT_EQ(state->mode, static_cast<uint8_t>(RobotMode::kPd));

  const auto later =
      wait_for_state(client, 5, [](const auto& p) { return p.mode != static_cast<uint8_t>(RobotMode::kPd); });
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
  const auto state = wait_for_state(
      client, 5, [](const auto& p) { return p.command_seq == 1; }, key);
  ASSERT_TRUE(state) << "a tagged command is taken, and its state is tagged";
  EXPECT_EQ(state->rejected_commands, 2u);
  EXPECT_FALSE(wait_for_state(
      attacker, 0.2, [](const auto&) { return true; }, key))
      << "the attacker bound nothing";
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
  deploy::Controller controller(
      exported.info(), [&](const float* h, float* a) { exported.act(h, a); }, *robot, options);
  // The controller's own port is flooded too: false states from a host that is not the robot.
  test::Flood to_controller{robot->local_port(), state_with_tick(1), 0, state_with_tick};
  std::thread flood_controller([&] { to_controller.run(flooding, sent_to_controller, 7u); });
  const nlohmann::json log = controller.run();
  flooding = false;
  flood.join();
  flood_controller.join();
  const deploy::SimServerStats stats = served.finish();
  uint64_t counted = 0;
  std::cout << sent << " flood packets sent, " << stats.accepted << " commands accepted, " << stats.rejected
            << " refused:";
  for (const auto& [reason, n] : stats.rejected_by_reason) counted += n, std::cout << " " << reason << " " << n << ",";
  std::cout << " controller " << log["summary"].dump() << "; " << sent_to_controller << " sent to the controller, "
            << robot->rejected_packets() << " refused there\n";
  EXPECT_GT(robot->rejected_packets(), 1000u) << sent_to_controller << " sent";
  EXPECT_LE(robot->rejected_packets(), sent_to_controller.load() + 40u)
      << "besides the flood, at most a few of the robot's own states (late ones)";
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
  EXPECT_LE(stats.accepted, log["ticks"].size() + 40u)
      << "only the controller's commands (ticks and its connection's dampings)";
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
  for (const double until = deploy::monotonic_s() + 5;
       deploy::monotonic_s() < until && (ticks.empty() || ticks.back() != 6);)
    if (auto p = robot.poll()) ticks.push_back(p->tick);
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.back(), 6u);
  for (uint64_t t : ticks) EXPECT_TRUE(t == 1 || t == 5 || t == 6) << "tick " << t << " taken";
  EXPECT_EQ(robot.rejected_packets(), 4u);
}

TEST(UdpRobot, BadAddressesAndBusyPortsAreInputErrors) {
  deploy::UdpSocket taken("127.0.0.1", 0);
  EXPECT_THROW(deploy::UdpSocket("127.0.0.1", taken.port()), InputError);
  EXPECT_THROW(deploy::UdpRobot("udp://127.0.0.1:" + std::to_string(taken.port()), 0.3), InputError)
      << "nobody answers";
  EXPECT_THROW(deploy::UdpRobot("tcp://127.0.0.1:5000"), InputError);
  EXPECT_THROW(deploy::UdpRobot("udp://127.0.0.1:notaport"), InputError);
}

}  // namespace
}  // namespace ftquad
