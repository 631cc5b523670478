// `deploy` and `simrobot` over the Go2's low level (DDS), end to end and checked by Unitree's
// own Python SDK: the SDK as the robot against our deploy, the SDK as the controller of our
// stand-in Go2, our two sides sim-to-sim, the refusal while another publisher writes
// rt/lowcmd, the dry run, and bad input. DDS runs on loopback alone (CYCLONEDDS_URI: the
// loopback-only configuration), each test in a domain of its own.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/robots/go2_robot.h"
#include "go2_helpers.h"
#include "helpers.h"
#include "simrobot_process.h"

namespace ftquad {
namespace {

namespace go2 = deploy::go2;

// The simulated Go2's robot.
const std::string kGo2Config = "configs/robots/go2.yaml";

// The test's DDS: the loopback-only configuration for every process it starts, its domain.
struct Go2Net {
  test::ScratchDir dir;
  int domain;
  std::string config_file;
  explicit Go2Net(int test) : domain(test::go2_domain(test)) {
    const std::string uri = test::loopback_config_uri(dir);
    config_file = uri.substr(std::string("file://").size());
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  std::string set_domain() const { return "--set unitree_go2.domain=" + std::to_string(domain); }
};

std::string json_list(const std::array<double, kNumJoints>& v) { return nlohmann::json(v).dump(); }

std::string deploy_go2(const std::string& policy, const Go2Net& net, const std::string& args) {
  return "deploy --policy " + policy + " --robot unitree-go2://lo " + net.set_domain() + " " + args;
}

// The vendor's SDK plays the robot (rt/lowstate with its CRC at 500 Hz, rt/lowcmd read):
// every command of a 4 s deploy run decodes there, carries the SDK's own CRC, the legs'
// gains and targets in range and the spare motors stopped; the states the SDK spoiled (a
// CRC, a NaN angle, a level flag) are refused by deploy and counted under their reasons.
TEST(Go2Sdk, TheVendorsSdkAsTheRobotChecksEveryCommandOfADeployRun) {
  const std::string python = test::sdk_python();
  if (python.empty()) GTEST_SKIP() << "no unitree_sdk2py in build/venv (scripts/setup.sh with FTQUAD_TEST=1)";
  Go2Net net(11);
  const std::string ts = test::exported_shipped_policy(net.dir), log = (net.dir.path / "deploy.json").string();
  const deploy::DeployInfo info = deploy::ExportedPolicy(ts).info();
  nlohmann::json sdk, j;
  for (int attempt = 0; attempt < 3; ++attempt) {  // a run stopped by the shared machine's timing is run again
    test::ChildProcess robot(net.dir, "sdk_robot",
                             {python, test::sdk_peer(), "robot", net.config_file, std::to_string(net.domain),
                              json_list(info.default_pose), json_list(info.joint_lower), json_list(info.joint_upper)});
    ASSERT_TRUE(robot.ready()) << robot.text();
    const auto r = test::ftquad(deploy_go2(ts, net, "--seconds 4 --log " + log));
    sdk = robot.stop();
    ASSERT_TRUE(r.code == 0 || r.code == kExitSafetyStop) << r.output;
    j = nlohmann::json::parse(std::ifstream(log));
    const auto reason = j["summary"]["safety_reason"];
    if (reason.is_null() || (reason != "stale_state" && reason != "missed_deadlines")) break;
    std::cerr << "attempt " << attempt + 1 << " stopped by the machine's timing: " << j["events"].dump() << "\n";
  }
  const auto& link = j["unitree_go2"];
  std::cout << "sdk: " << sdk.dump() << "\nlink: " << link.dump() << "\n";
  EXPECT_GT(sdk["commands"].get<int>(), 500) << "500 commands a second for 4 s (the SDK's reader keeps the newest)";
  EXPECT_EQ(sdk["crc_equal"], sdk["commands"]) << "every command's crc is the SDK's CRC().Crc";
  EXPECT_EQ(sdk["wrong"], 0) << sdk["first_wrong"].dump();
  EXPECT_EQ(link["dds_config"], "CYCLONEDDS_URI") << "the configuration the environment names";
  const std::map<std::string, uint64_t> spoiled = sdk["spoiled"], refused = link["rejected_by_reason"];
  EXPECT_EQ(spoiled, (std::map<std::string, uint64_t>{{"crc", 10}, {"not_finite", 10}, {"level_flag", 10}}));
  EXPECT_EQ(refused, spoiled) << "each spoiled state refused under its reason";
  EXPECT_GT(link["states_accepted"].get<int>(), 1000);
  EXPECT_TRUE(j["summary"]["survived"].get<bool>()) << j["events"].dump();
}

// The vendor's SDK plays the controller: a stand-up program on its API (PD from lying to
// the standing pose over 2 s) drives `simrobot --protocol unitree-go2`, which stands: the
// trunk within 3 cm of the height the same PD holds in-process, every joint within 0.05 rad
// of the angle it holds there and within 0.15 rad of the standing pose (Kp 60 under the
// robot's weight: the calves sit 0.06-0.09 rad off it).
TEST(Go2Sdk, TheVendorsSdkAsTheControllerStandsTheStandInGo2Up) {
  const std::string python = test::sdk_python();
  if (python.empty()) GTEST_SKIP() << "no unitree_sdk2py in build/venv (scripts/setup.sh with FTQUAD_TEST=1)";
  Go2Net net(12);
  const EnvSpec spec = test::spec_with({}, kGo2Config);
  const auto& standing = spec.robot.default_pose;
  test::ChildProcess sim(
      net.dir, "simrobot",
      {FTQUAD_BINARY, "simrobot", "--protocol", "unitree-go2", "--config", test::source_path(kGo2Config), "--set",
       "unitree_go2.domain=" + std::to_string(net.domain), "--seconds", "4"});
  ASSERT_TRUE(sim.ready("listening")) << sim.text();
  test::ChildProcess sdk(
      net.dir, "sdk_stand",
      {python, test::sdk_peer(), "stand", net.config_file, std::to_string(net.domain), json_list(standing), "4.5"});
  const nlohmann::json robot = sim.wait(60);  // it ends after 4 simulated seconds
  const nlohmann::json peer = sdk.wait(30);
  std::cout << "simrobot: " << robot.dump() << "\nsdk: " << peer.dump() << "\n";
  ASSERT_TRUE(robot.contains("q")) << sim.text();
  EXPECT_EQ(robot["rejected_commands"], 0) << robot.dump();
  EXPECT_GT(robot["accepted_commands"].get<int>(), 1000);
  EXPECT_EQ(robot["most_lowcmd_publishers"], 1);
  // The reference: the same PD on the same model, held in-process for 3 s.
  deploy::SimRobot reference(spec, {});
  deploy::MotorCommand hold;
  hold.q = standing;
  hold.kp.fill(60);
  hold.kd.fill(5);
  while (reference.time() < 3) reference.step(hold);
  EXPECT_NEAR(robot["trunk_height_m"].get<double>(), reference.trunk_height(), 0.03);
  EXPECT_GT(robot["trunk_height_m"].get<double>(), 0.2) << "standing, not lying";
  const deploy::RobotState held = reference.state();
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_NEAR(robot["q"][j].get<double>(), held.q[j], 0.05) << "joint " << j << ": as the same PD holds it";
    EXPECT_NEAR(robot["q"][j].get<double>(), standing[j], 0.15) << "joint " << j << ": the standing pose";
  }
}

// Our deploy against our stand-in over the Go2's topics: the shipped policy runs its 6 s,
// every state and command accepted, one publisher on rt/lowcmd; and the dry run puts
// nothing on DDS (a robot-side reader hears no command) and logs what it would have sent.
TEST(Go2Deploy, SimToSimOverDdsAndADryRunThatSendsNothing) {
  Go2Net net(13);
  const std::string ts = test::exported_shipped_policy(net.dir), log = (net.dir.path / "deploy.json").string();
  nlohmann::json j, robot;
  for (int attempt = 0; attempt < 3; ++attempt) {  // a run stopped by the shared machine's timing is run again
    test::ChildProcess sim(net.dir, "simrobot",
                           {FTQUAD_BINARY, "simrobot", "--protocol", "unitree-go2", "--set",
                            "unitree_go2.domain=" + std::to_string(net.domain)});
    ASSERT_TRUE(sim.ready("listening")) << sim.text();
    const auto r = test::ftquad(deploy_go2(ts, net, "--seconds 6 --log " + log));
    robot = sim.stop();
    ASSERT_TRUE(r.code == 0 || r.code == kExitSafetyStop) << r.output;
    j = nlohmann::json::parse(std::ifstream(log));
    const auto reason = j["summary"]["safety_reason"];
    if (reason.is_null() || (reason != "stale_state" && reason != "missed_deadlines")) break;
    std::cerr << "attempt " << attempt + 1 << " stopped by the machine's timing: " << j["events"].dump() << "\n";
  }
  std::cout << "deploy: " << j["summary"].dump() << "\nlink: " << j["unitree_go2"].dump() << "\nrobot: " << robot.dump()
            << "\n";
  EXPECT_TRUE(j["summary"]["survived"].get<bool>()) << j["events"].dump();
  EXPECT_EQ(j["unitree_go2"]["states_rejected"], 0);
  EXPECT_GT(j["unitree_go2"]["states_accepted"].get<int>(), 2000);
  EXPECT_EQ(robot["rejected_commands"], 0) << robot.dump();
  EXPECT_GT(robot["accepted_commands"].get<int>(), 2000);
  EXPECT_EQ(robot["most_lowcmd_publishers"], 1);
  EXPECT_GT(robot["travelled_m"].get<double>(), 0.5) << "the policy walks";
  EXPECT_TRUE(j["summary"]["distance_m"].is_null()) << "the Go2's LowState_ carries no position";
  EXPECT_TRUE(j["summary"]["mean_forward_velocity"].is_null());

  go2::DdsChannel listener(go2::DdsChannel::Side::kRobot, net.domain, go2::loopback_config());
  std::filesystem::remove(log);
  const auto r = test::ftquad(deploy_go2(ts, net, "--dry-run --seconds 2 --startup 1 --log " + log));
  ASSERT_EQ(r.code, 0) << r.output;
  uint8_t buffer[go2::kCommandSize];
  EXPECT_LT(listener.take(buffer, sizeof(buffer), 0), 0) << "a command reached rt/lowcmd";
  EXPECT_EQ(listener.publishers_of_read_topic(), 0);
  const auto dry = nlohmann::json::parse(std::ifstream(log))["unitree_go2"]["dry_run"];
  EXPECT_GT(dry["commands_not_sent"].get<int>(), 500) << dry.dump();
  EXPECT_EQ(dry["last_command"]["legs"].size(), 12u);
  EXPECT_EQ(dry["last_command"]["hex"].get<std::string>().size(), 2 * go2::kCommandSize);
}

// The robot's own controller is not ours to fight: while another publisher writes rt/lowcmd
// (the walking service unreleased), deploy refuses with one message, and writes nothing.
TEST(Go2Deploy, RefusesToStartWhileAnotherPublisherWritesLowcmd) {
  Go2Net net(14);
  const std::string ts = test::exported_shipped_policy(net.dir), log = (net.dir.path / "deploy.json").string();
  test::ChildProcess sim(net.dir, "simrobot",
                         {FTQUAD_BINARY, "simrobot", "--protocol", "unitree-go2", "--set",
                          "unitree_go2.domain=" + std::to_string(net.domain)});
  ASSERT_TRUE(sim.ready("listening")) << sim.text();
  go2::DdsChannel walking_service(go2::DdsChannel::Side::kController, net.domain, go2::loopback_config());
  const auto damping = go2::encode(deploy::go2_low_cmd(deploy::MotorCommand::damping(), {}, 1.0));
  std::atomic<bool> on{true};
  std::atomic<int> heard{0};
  std::thread writer([&] {
    uint8_t buffer[go2::kStateSize];
    while (on) {
      walking_service.write(damping.data(), damping.size());
      if (walking_service.take(buffer, sizeof(buffer), 0.002) > 0) ++heard;
    }
  });
  for (int k = 0; k < 4000 && heard < 50; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(heard, 50) << "the stand-in never answered the other publisher";
  const auto r = test::ftquad(deploy_go2(ts, net, "--seconds 4 --log " + log));
  on = false;
  writer.join();
  const nlohmann::json robot = sim.stop();
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("another publisher is writing rt/lowcmd"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("release"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(log));
  EXPECT_EQ(robot["rejected_by_reason"].count("foreign publisher"), 0u) << "deploy wrote nothing: " << robot.dump();
}

// Bad input: one message, exit 2, no log, nothing on rt/lowcmd.
TEST(Go2Deploy, BadInputIsOneMessageAndExitCode2) {
  Go2Net net(15);
  const std::string ts = test::exported_shipped_policy(net.dir), log = (net.dir.path / "deploy.json").string();
  go2::DdsChannel listener(go2::DdsChannel::Side::kRobot, net.domain, go2::loopback_config());
  const std::string robot = " --robot unitree-go2://lo --log " + log + " ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"deploy --policy " + ts + " --robot unitree-go2:// --log " + log, "give the network interface"},
      {"deploy --policy " + ts + " --robot unitree-go2://nosuch0 --log " + log, "no network interface 'nosuch0'"},
      {"deploy --policy " + ts + robot + "--set unitree_go2.domain=233", "unitree_go2.domain must be within 0..232"},
      {"deploy --policy " + ts + robot + "--set unitree_go2.domain=-1", "unitree_go2.domain must be within 0..232"},
      {"deploy --policy " + ts + robot + "--set unitree_go2.rate_hz=0", "unitree_go2.rate_hz"},
      {"deploy --policy " + ts + robot + "--key-file " + net.dir.write("k", std::string(32, 'k')), "no key"},
      {deploy_go2(ts, net, "--log " + log), "no state from the Go2 on rt/lowstate"},
      {"simrobot --protocol unitree-go2 --interface nosuch0", "no network interface 'nosuch0'"},
      {"simrobot --protocol unitree-go2 --port 17000", "--port"},
      {"simrobot --protocol unitree-go2 --set unitree_go2.domain=500", "unitree_go2.domain"},
  };
  for (const auto& [command, message] : cases) {
    const auto r = test::ftquad(command);
    EXPECT_EQ(r.code, 2) << command << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << command << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << command << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(log)) << command;
  }
  uint8_t buffer[go2::kCommandSize];
  EXPECT_LT(listener.take(buffer, sizeof(buffer), 0), 0) << "a command reached rt/lowcmd";
}

}  // namespace
}  // namespace ftquad
