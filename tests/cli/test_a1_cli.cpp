// `deploy` over the Unitree A1's low-level protocol end to end: against `simrobot --protocol
// unitree-a1` on loopback, a dry run, a power spike from a robot that reports one, and bad
// input. Every datagram goes to 127.0.0.1.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/simrobot_process.h"
#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/wire/unitree_a1.h"
#include "helpers.h"

namespace ftquad {
namespace {

namespace a1 = deploy::a1;

std::string deploy_a1(const std::string& policy, int port, const std::string& args) {
  return "deploy --policy " + policy + " --robot unitree-a1://127.0.0.1:" + std::to_string(port) +
         " --set unitree_a1.local_port=0 " + args;
}

// Sim-to-sim over the A1's exact bytes: the shipped policy walks on through a hardlock of
// FR_thigh at 3 s. The send loop's figures are in the log.
TEST(A1Deploy, SimToSimOverTheA1WireWalksThroughAHardlock) {
  test::ScratchDir dir;
  const std::string ts = test::exported_shipped_policy(dir), log = (dir.path / "deploy.json").string();
  nlohmann::json j, robot;
  // As the udp:// loopback test: a run stopped by the shared machine's timing is run again.
  // A power stop is not: the shipped policy trained under the A1's power guard, and its
  // stumble after the lock stays far under the 1 kW limit (results/failure_jt_cnn/).
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int port = test::free_port();
    test::SimRobotProcess sim(dir, port, {"--protocol", "unitree-a1", "--lock", "FR_thigh@3"});
    ASSERT_TRUE(sim.ready());
    const auto r = test::ftquad(deploy_a1(ts, port, "--seconds 12 --log " + log));
    ASSERT_TRUE(r.code == 0 || r.code == kExitSafetyStop) << r.output;
    robot = sim.stop();
    j = nlohmann::json::parse(std::ifstream(log));
    const auto reason = j["summary"]["safety_reason"];
    if (reason.is_null() || (reason != "stale_state" && reason != "missed_deadlines")) break;
    std::cerr << "attempt " << attempt + 1 << " stopped by the machine's timing: " << j["events"].dump() << "\n";
  }
  std::cout << "deploy: " << j["summary"].dump() << "\nlink: " << j["unitree_a1"].dump() << "\nrobot: " << robot.dump()
            << "\n";
  EXPECT_TRUE(j["summary"]["survived"].get<bool>()) << j["events"].dump();
  EXPECT_GT(robot["travelled_m"].get<double>(), 1.5) << robot.dump();  // 1.9-2.8 m in 20 runs
  EXPECT_LT(j["unitree_a1"]["peak_power_w"].get<double>(), 800) << "within the power guard, with room";
  EXPECT_EQ(robot["rejected_commands"], 0) << robot.dump();
  // The A1's state carries no position: the distance is the robot's to say, not deploy's.
  EXPECT_TRUE(j["summary"]["distance_m"].is_null()) << j["summary"].dump();
  EXPECT_TRUE(j["summary"]["mean_forward_velocity"].is_null()) << j["summary"].dump();
  EXPECT_TRUE(j["ticks"].back()["position"].is_null());
  const auto& link = j["unitree_a1"];
  EXPECT_EQ(link["states_rejected"], 0);
  EXPECT_GT(link["states_accepted"].get<int>(), 1000) << "about 500 states a second";
  EXPECT_TRUE(link["send_jitter_us"].contains("p99"));
  EXPECT_GT(robot["accepted_commands"].get<int>(), 1000);
}

// --dry-run puts nothing on the network (a socket at the robot's address hears nothing) and
// logs what it would have sent.
TEST(A1Deploy, ADryRunSendsNothingAndLogsWhatItWouldHaveSent) {
  test::ScratchDir dir;
  const std::string ts = test::exported_shipped_policy(dir), log = (dir.path / "deploy.json").string();
  deploy::UdpSocket listener("127.0.0.1", 0);
  const auto r = test::ftquad(deploy_a1(ts, listener.port(), "--dry-run --seconds 2 --startup 1 --log " + log));
  ASSERT_EQ(r.code, 0) << r.output;
  uint8_t buffer[1024];
  EXPECT_LT(listener.receive(buffer, sizeof(buffer), 0.2), 0) << "a datagram reached the robot's address";
  const auto j = nlohmann::json::parse(std::ifstream(log));
  const auto& dry = j["unitree_a1"]["dry_run"];
  EXPECT_GT(dry["commands_not_sent"].get<int>(), 500) << dry.dump();
  EXPECT_EQ(dry["last_command"]["legs"].size(), 12u);
  EXPECT_EQ(dry["last_command"]["hex"].get<std::string>().size(), 2 * a1::kCommandSize);
  EXPECT_EQ(j["ticks"].size(), 100u);
}

// A robot whose states report a power spike: damping within 6 states, the event with its
// reason, and deploy's exit code for a safety stop.
TEST(A1Deploy, APowerSpikeEndsInDampingWithItsReasonAndExitCode) {
  test::ScratchDir dir;
  const std::string ts = test::exported_shipped_policy(dir), log = (dir.path / "deploy.json").string();
  const deploy::DeployInfo info = deploy::ExportedPolicy(ts).info();
  deploy::UdpSocket fake("127.0.0.1", 0);
  std::atomic<bool> done{false};
  long spike_from = -1, damped_at = -1;
  std::thread robot([&] {
    uint8_t buffer[1024];
    deploy::Endpoint controller;
    for (long k = 0; !done;) {
      const long n = fake.receive(buffer, sizeof(buffer), 0.05, &controller);
      if (n < 0) continue;
      a1::LowCmd c;
      if (a1::decode(buffer, static_cast<size_t>(n), c) != a1::WireError::kNone) continue;
      if (spike_from >= 0 && damped_at < 0 && c.motor[1].kp == 0) damped_at = k;
      a1::LowState s = k >= 600 ? test::with_power(300) : a1::LowState();  // a standing robot, then 3.6 kW
      if (k == 600) spike_from = k;
      s.foot_force = {60, 60, 60, 60};
      for (int j = 0; j < kNumJoints; ++j) s.motor[j].q = static_cast<float>(info.default_pose[j]);
      const auto bytes = a1::encode(s);
      fake.send_to(controller, std::vector<uint8_t>(bytes.begin(), bytes.end()));
      ++k;
    }
  });
  const auto r = test::ftquad(deploy_a1(ts, fake.port(), "--seconds 3 --startup 0.5 --log " + log));
  done = true;
  robot.join();
  EXPECT_EQ(r.code, kExitSafetyStop) << r.output;
  ASSERT_GE(spike_from, 0) << "the run ended before the spike";
  ASSERT_GE(damped_at, 0) << "no damping came";
  const auto j = nlohmann::json::parse(std::ifstream(log));
  // Damping follows the sixth state over the limit; each answer that came too late for its
  // exchange (none on a quiet machine) lets one more command out before its state is judged.
  EXPECT_LE(damped_at - spike_from, 6 + j["unitree_a1"]["missed_replies"].get<long>()) << j["unitree_a1"].dump();
  ASSERT_FALSE(j["events"].empty());
  EXPECT_EQ(j["events"][0]["reason"], "power_protection") << j["events"].dump();
  EXPECT_NE(r.output.find("power_protection"), std::string::npos) << r.output;
}

TEST(A1Deploy, BadInputIsOneMessageAndExitCode2) {
  test::ScratchDir dir;
  const std::string ts = test::exported_shipped_policy(dir), log = (dir.path / "deploy.json").string();
  const int port = test::free_port();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"deploy --policy " + ts + " --robot unitree-a1:// --log " + log, "names no host"},
      {"deploy --policy " + ts + " --robot unitree-a1://127.0.0.1:70000 --log " + log, "1..65535"},
      {deploy_a1(ts, port, "--set unitree_a1.rate_hz=0 --log " + log), "unitree_a1.rate_hz"},
      {deploy_a1(ts, port, "--set unitree_a1.foot_force_threshold=-1 --log " + log), "unitree_a1.foot_force_threshold"},
      {deploy_a1(ts, port, "--set unitree_a1.power_factor=11 --log " + log), "unitree_a1.power_factor"},
      {deploy_a1(ts, port, "--key-file " + dir.write("k", std::string(32, 'k')) + " --log " + log), "no key"},
      {"deploy --policy " + ts + " --robot sim --dry-run --log " + log, "--dry-run"},
      {deploy_a1(ts, port, "--log " + log),
       "no valid state from the A1 at unitree-a1://127.0.0.1:" + std::to_string(port)},
      {"simrobot --port " + std::to_string(port) + " --protocol a1", "--protocol"},
  };
  for (const auto& [command, message] : cases) {
    const auto r = test::ftquad(command);
    EXPECT_EQ(r.code, 2) << command << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << command << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(log)) << command;
  }
}

}  // namespace
}  // namespace ftquad
