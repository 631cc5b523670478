// `deploy`'s command sources from the command line: UDP velocity packets, the terminal's
// keys and the A1's remote steering a run, and the command options' errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <sstream>
#include <thread>

#include "deploy_helpers.h"
#include "ftquad/deploy/wire/ftquad_protocol.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::VelocityPacket;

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
