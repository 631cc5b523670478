// The Unitree A1's low-level protocol: the codec against an independent encoder of the
// published layout (tests/deploy/a1_wire_check.py), the link's refusals and safety and the
// remote's chords (`deploy` against `simrobot --protocol unitree-a1`:
// tests/cli/test_a1_cli.cpp). Every datagram goes to 127.0.0.1.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <thread>

#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/control/controller.h"
#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/deploy/robots/a1_robot.h"
#include "ftquad/deploy/robots/realtime.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::MotorCommand;
namespace a1 = deploy::a1;

// Random values of every field, some beyond the int16 range of the fixed-point ones.
struct Random {
  std::mt19937 rng;
  float real(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); }
  template <typename T>
  T integer() {
    return static_cast<T>(rng());
  }
  template <typename T, size_t N>
  void fill(std::array<T, N>& a) {
    for (T& v : a) v = integer<T>();
  }
  a1::Header header() {
    return {integer<uint8_t>(), integer<uint16_t>(), integer<uint16_t>(), integer<uint32_t>(), integer<uint8_t>()};
  }
};

a1::LowCmd random_command(Random& r) {
  a1::LowCmd c;
  c.header = r.header();
  for (auto& m : c.motor) {
    m = {r.integer<uint8_t>(),
         r.real(-5, 5),
         r.real(-30, 30),
         r.real(-150, 150),
         r.real(-100, 1100),
         r.real(-10, 2100),
         {}};
    r.fill(m.reserve);
  }
  r.fill(c.led), r.fill(c.wireless_remote);
  c.reserve = r.integer<uint32_t>();
  return c;
}

a1::LowState random_state(Random& r) {
  a1::LowState s;
  s.header = r.header();
  s.imu = {{r.real(-1, 1), r.real(-1, 1), r.real(-1, 1), r.real(-1, 1)},
           {r.real(-9, 9), r.real(-9, 9), r.real(-9, 9)},
           {r.real(-30, 30), r.real(-30, 30), r.real(-30, 30)},
           {r.real(-3, 3), r.real(-3, 3), r.real(-3, 3)},
           r.integer<int8_t>()};
  for (auto& m : s.motor) {
    m = {r.integer<uint8_t>(), r.real(-3, 3),   r.real(-40, 40),      r.integer<int16_t>(), r.real(-150, 150),
         r.real(-3, 3),        r.real(-40, 40), r.integer<int16_t>(), r.integer<int8_t>(),  {}};
    r.fill(m.reserve);
  }
  r.fill(s.foot_force), r.fill(s.foot_force_est), r.fill(s.wireless_remote);
  s.tick = r.integer<uint32_t>();
  s.reserve = r.integer<uint32_t>();
  return s;
}

nlohmann::json header_json(const a1::Header& h) {
  return {{"level_flag", h.level_flag},
          {"comm_version", h.comm_version},
          {"robot_id", h.robot_id},
          {"sn", h.sn},
          {"bandwidth", h.bandwidth}};
}

nlohmann::json fields_of(const a1::LowCmd& c) {
  nlohmann::json j = header_json(c.header), motors = nlohmann::json::array();
  for (const auto& m : c.motor)
    motors.push_back({{"mode", m.mode},
                      {"q", m.q},
                      {"dq", m.dq},
                      {"tau", m.tau},
                      {"kp", m.kp},
                      {"kd", m.kd},
                      {"reserve", m.reserve}});
  j["motors"] = motors;
  j["led"] = c.led;
  j["wireless_remote"] = c.wireless_remote;
  j["reserve"] = c.reserve;
  return j;
}

nlohmann::json fields_of(const a1::LowState& s) {
  nlohmann::json j = header_json(s.header), motors = nlohmann::json::array();
  j["imu"] = {{"quaternion", s.imu.quaternion},
              {"gyroscope", s.imu.gyroscope},
              {"accelerometer", s.imu.accelerometer},
              {"rpy", s.imu.rpy},
              {"temperature", s.imu.temperature}};
  for (const auto& m : s.motor)
    motors.push_back({{"mode", m.mode},
                      {"q", m.q},
                      {"dq", m.dq},
                      {"ddq", m.ddq},
                      {"tau_est", m.tau_est},
                      {"q_raw", m.q_raw},
                      {"dq_raw", m.dq_raw},
                      {"ddq_raw", m.ddq_raw},
                      {"temperature", m.temperature},
                      {"reserve", m.reserve}});
  j["motors"] = motors;
  j["foot_force"] = s.foot_force;
  j["foot_force_est"] = s.foot_force_est;
  j["tick"] = s.tick;
  j["wireless_remote"] = s.wireless_remote;
  j["reserve"] = s.reserve;
  return j;
}

template <size_t N>
std::string hex(const std::array<uint8_t, N>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : bytes) s += {digits[b >> 4], digits[b & 15]};
  return s;
}

// The independent encoder (Python's struct, the CRC as CRC-32/MPEG-2 over each word's bytes
// in reverse order) agrees byte for byte with ours on random commands and states, and ours
// decodes its own bytes back to the fields (the fixed-point ones to their int16 steps).
TEST(A1Wire, AgreesWithAnIndependentEncoderOfThePublishedLayout) {
  test::ScratchDir dir;
  const auto file = dir.path / "vectors.jsonl";
  std::ofstream out(file);
  Random r{std::mt19937(7)};
  for (int k = 0; k < 1000; ++k) {
    a1::LowCmd c = random_command(r);
    c.header.level_flag = a1::kLowLevel;  // the decoder refuses the others
    const auto cb = a1::encode(c);
    out << nlohmann::json({{"kind", "command"}, {"fields", fields_of(c)}, {"bytes", hex(cb)}}).dump() << "\n";
    a1::LowCmd back;
    ASSERT_EQ(a1::decode(cb.data(), cb.size(), back), a1::WireError::kNone);
    for (int m = 0; m < a1::kMotors; ++m) {
      EXPECT_EQ(back.motor[m].q, c.motor[m].q);
      EXPECT_EQ(a1::to_fixed(back.motor[m].kp, 32), a1::to_fixed(c.motor[m].kp, 32));
    }
    EXPECT_EQ(a1::encode(back), cb) << "decoding loses nothing the wire holds";

    a1::LowState s = random_state(r);
    s.header.level_flag = a1::kLowLevel;  // the decoder refuses the others
    const auto sb = a1::encode(s);
    out << nlohmann::json({{"kind", "state"}, {"fields", fields_of(s)}, {"bytes", hex(sb)}}).dump() << "\n";
    a1::LowState sback;
    ASSERT_EQ(a1::decode(sb.data(), sb.size(), sback), a1::WireError::kNone);
    EXPECT_EQ(sback.tick, s.tick);
    EXPECT_EQ(sback.motor[19].ddq_raw, s.motor[19].ddq_raw);
    EXPECT_EQ(a1::encode(sback), sb);
  }
  out.close();
  const auto check =
      test::ftquad_command("python3 " + test::source_path("tests/deploy/a1_wire_check.py") + " " + file.string());
  EXPECT_EQ(check.code, 0) << check.output;
  EXPECT_NE(check.output.find("2000 record"), std::string::npos) << check.output;
  const auto self =
      test::ftquad_command("python3 " + test::source_path("tests/deploy/a1_wire_check.py") + " --self-test");
  EXPECT_EQ(self.code, 0) << "the independent CRC gives CRC-32/MPEG-2's check value 0x0376E6E7: " << self.output;
}

// A state with a flipped CRC bit, one byte short, a level flag of 0x00 or a NaN joint angle
// is refused and counted under its reason, and never becomes the controller's state.
TEST(A1Link, RefusesAndCountsBadStatesUnderTheirReasons) {
  deploy::A1Link link{deploy::A1Options::from_config(Config())};
  Random r{std::mt19937(3)};
  a1::LowState s = random_state(r);
  s.header.level_flag = a1::kLowLevel;
  const auto good = a1::encode(s);
  auto crc = good;
  crc[766 + 3] ^= 0x10;  // a bit of the stored CRC
  link.receive(crc.data(), crc.size());
  link.receive(good.data(), good.size() - 1);
  a1::LowState high = s;
  high.header.level_flag = 0x00;
  const auto level = a1::encode(high);
  link.receive(level.data(), level.size());
  a1::LowState nan = s;
  nan.motor[4].q = NAN;
  const auto nan_bytes = a1::encode(nan);
  link.receive(nan_bytes.data(), nan_bytes.size());
  EXPECT_FALSE(link.take_state()) << "no refused state reaches the controller";
  EXPECT_EQ(link.rejected(), 4u);
  const std::map<std::string, uint64_t> reasons{{"crc", 1}, {"size", 1}, {"level_flag", 1}, {"not_finite", 1}};
  EXPECT_EQ(link.rejected_by_reason(), reasons);
  link.receive(good.data(), good.size());
  const auto taken = link.take_state();
  ASSERT_TRUE(taken);
  EXPECT_FLOAT_EQ(static_cast<float>(taken->q[7]), s.motor[7].q);
  EXPECT_FALSE(link.take_state()) << "each state is taken once";
}

// The observation's inputs come from the state: joints 0-11, the IMU, contacts from the foot
// force over the configured threshold, the remote's sticks and buttons.
TEST(A1Link, StateGivesJointsImuContactsAndTheRemote) {
  a1::LowState s;
  s.motor[2].q = -1.5f;
  s.motor[2].dq = 0.25f;
  s.motor[2].tau_est = 3.5f;
  s.motor[12].q = 9;  // beyond the legs: not read
  s.imu.quaternion = {0.9f, 0.1f, 0.2f, 0.3f};
  s.imu.gyroscope = {0.5f, -0.5f, 1};
  s.foot_force = {5, 25, 20, 300};
  s.wireless_remote = a1::remote_bytes({static_cast<uint16_t>(a1::kL2 | a1::kB), 0.5f, -0.25f, 1.0f, 0, -1.0f});
  const deploy::RobotState r = deploy::to_robot_state(s, 20);
  EXPECT_DOUBLE_EQ(r.q[2], -1.5);
  EXPECT_DOUBLE_EQ(r.qdot[2], 0.25);
  EXPECT_DOUBLE_EQ(r.tau_est[2], 3.5);
  EXPECT_FLOAT_EQ(static_cast<float>(r.quat[3]), 0.3f);
  EXPECT_FLOAT_EQ(static_cast<float>(r.gyro[2]), 1.0f);
  EXPECT_EQ(r.contacts, (std::array<bool, 4>{false, true, false, true})) << "strictly over the threshold";
  ASSERT_TRUE(r.remote);
  EXPECT_TRUE(r.remote->held(deploy::kStopChord));
  EXPECT_FALSE(r.remote->held(deploy::kStartChord));
  EXPECT_FLOAT_EQ(r.remote->ly, -1.0f);
  EXPECT_FLOAT_EQ(r.remote->rx, -0.25f);
}

// A PD target goes out on motors 0-11 with q clamped to the A1's limits; motors 12-19 carry
// the SDK's neutral command; damping is Kp 0 with the configured Kd toward zero velocity.
TEST(A1Link, CommandsClampTheTargetAndKeepTheOtherMotorsNeutral) {
  MotorCommand c;
  for (int j = 0; j < kNumJoints; ++j) {
    c.q[j] = j % 3 == 0 ? 1.5 : j % 3 == 1 ? 0.7 : -3.0;  // hip and calf beyond the limits
    c.kp[j] = 20;
    c.kd[j] = 0.5;
  }
  deploy::A1Options options = deploy::A1Options::from_config(Config());
  options.damping_kd = 4;
  deploy::A1Link link(options);
  link.set_target(c);
  const auto bytes = link.next_command();
  a1::LowCmd sent;
  ASSERT_EQ(a1::decode(bytes.data(), bytes.size(), sent), a1::WireError::kNone);
  EXPECT_FLOAT_EQ(sent.motor[0].q, 0.802f);
  EXPECT_FLOAT_EQ(sent.motor[1].q, 0.7f);
  EXPECT_FLOAT_EQ(sent.motor[11].q, -2.7f);
  EXPECT_FLOAT_EQ(sent.motor[4].kp, 20.0f);
  EXPECT_FLOAT_EQ(sent.motor[4].kd, 0.5f);
  EXPECT_EQ(sent.motor[4].mode, a1::kModeServo);
  for (int m = 12; m < a1::kMotors; ++m) {
    EXPECT_EQ(sent.motor[m].mode, a1::kModeServo);
    EXPECT_FLOAT_EQ(sent.motor[m].q, a1::kNoPositionTarget);
    EXPECT_FLOAT_EQ(sent.motor[m].dq, a1::kNoVelocityTarget);
    EXPECT_EQ(sent.motor[m].kp, 0.0f);
  }
  link.damp();
  link.set_target(c);
  const auto damping = link.next_command();
  ASSERT_EQ(a1::decode(damping.data(), damping.size(), sent), a1::WireError::kNone);
  EXPECT_EQ(sent.motor[3].kp, 0.0f) << "no target after damp(), whatever comes";
  EXPECT_FLOAT_EQ(sent.motor[3].kd, 4.0f);
  EXPECT_EQ(sent.motor[3].dq, 0.0f);
  const MotorCommand robot_side = deploy::from_low_cmd(sent);
  EXPECT_EQ(robot_side.kp[3], 0.0);
  EXPECT_EQ(robot_side.kd[3], 4.0) << "the simulated A1 reads it as damping";
}

// Power protection as the SDK's: a counter up per state over 1000 W x factor / 10, down per
// state under; past 5 the link sends only damping and reports the fault, with its reason.
TEST(A1Link, APowerSpikeDampsWithinSixStates) {
  deploy::A1Options options = deploy::A1Options::from_config(Config());
  options.power_factor = 5;  // 500 W
  deploy::A1Link link(options);
  MotorCommand walk;
  walk.kp.fill(20);
  link.set_target(walk);
  const auto under = a1::encode(test::with_power(500.0 / 12 - 1)), over = a1::encode(test::with_power(100));
  for (int k = 0; k < 3; ++k) link.receive(over.data(), over.size());
  for (int k = 0; k < 4; ++k) link.receive(under.data(), under.size());
  EXPECT_FALSE(link.fault()) << "three over, then under: the counter falls back";
  int states = 0;
  a1::LowCmd sent;
  for (; states < 20; ++states) {
    const auto bytes = link.next_command();
    ASSERT_EQ(a1::decode(bytes.data(), bytes.size(), sent), a1::WireError::kNone);
    if (sent.motor[0].kp == 0) break;
    link.receive(over.data(), over.size());
  }
  EXPECT_EQ(states, 6) << "damping goes out after the sixth state over the limit";
  ASSERT_TRUE(link.fault());
  EXPECT_EQ(link.fault()->reason, "power_protection");
  EXPECT_NE(link.fault()->detail.find("500"), std::string::npos) << link.fault()->detail;
  EXPECT_DOUBLE_EQ(link.peak_power_w(), 1200);
}

// The robot's address is used only when given: the URL has no default host, and nothing
// in the code or the configs holds the A1's address.
TEST(A1Url, TheRobotsAddressIsUsedOnlyWhenGiven) {
  EXPECT_EQ(deploy::parse_a1_url("unitree-a1://127.0.0.1"), std::make_pair(std::string("127.0.0.1"), 8007));
  EXPECT_EQ(deploy::parse_a1_url("unitree-a1://localhost:9000"), std::make_pair(std::string("localhost"), 9000));
  for (const char* bad : {"unitree-a1://", "unitree-a1://:8007", "unitree-a1://h:0", "unitree-a1://h:70000",
                          "unitree-a1://h:x", "udp://h:1"})
    EXPECT_THROW(deploy::parse_a1_url(bad), InputError) << bad;
  const std::regex address(R"(192\.168\.123\.)");
  for (const char* folder : {"src", "configs"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(test::source_path(folder))) {
      if (!entry.is_regular_file()) continue;
      std::ifstream in(entry.path());
      const std::string text((std::istreambuf_iterator<char>(in)), {});
      EXPECT_FALSE(std::regex_search(text, address)) << entry.path() << " holds the robot's network";
    }
}

// The remote's chords: with start_on_remote the policy waits in the default pose after the
// ramp until L2 + A; L2 + B ends the run in damping.
class WithRemote : public deploy::RobotInterface {
 public:
  explicit WithRemote(deploy::RobotInterface& robot) : robot_(robot) {}
  std::optional<deploy::RobotState> poll() override {
    auto s = robot_.poll();
    if (s) s->remote = remote;
    return s;
  }
  void send(const MotorCommand& c) override { robot_.send(c); }
  a1::Remote remote;

 private:
  deploy::RobotInterface& robot_;
};

TEST(Controller, TheRemotesChordsStartThePolicyAndStopTheRun) {
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  deploy::SimRobot sim(test::spec_with({}), {});
  deploy::InProcessRobot in_process(sim, exported.info().control_dt);
  WithRemote robot(in_process);
  deploy::DeployOptions options;
  options.startup_s = 0.4;
  options.realtime = false;
  options.start_on_remote = true;
  deploy::Controller controller(
      exported.info(), [&](const float* h, float* a) { exported.act(h, a); }, robot, options);
  for (int k = 0; k < 50; ++k) robot.send(controller.tick(robot.poll(), false));
  EXPECT_EQ(controller.phase(), deploy::Phase::kStartup) << "1 s, the ramp long done: still waiting for the chord";
  robot.remote.buttons = a1::kA;  // A alone is not the chord
  robot.send(controller.tick(robot.poll(), false));
  EXPECT_EQ(controller.phase(), deploy::Phase::kStartup);
  robot.remote.buttons = deploy::kStartChord;
  robot.send(controller.tick(robot.poll(), false));
  EXPECT_EQ(controller.phase(), deploy::Phase::kPolicy);
  robot.remote.buttons = 0;
  for (int k = 0; k < 10; ++k) robot.send(controller.tick(robot.poll(), false));
  EXPECT_EQ(controller.phase(), deploy::Phase::kPolicy);
  robot.remote.buttons = deploy::kStopChord | a1::kUp;
  const MotorCommand c = controller.tick(robot.poll(), false);
  EXPECT_EQ(c.mode, deploy::RobotMode::kDamping);
  EXPECT_TRUE(controller.operator_stopped());
  robot.remote.buttons = 0;
  EXPECT_EQ(controller.tick(robot.poll(), false).mode, deploy::RobotMode::kDamping) << "a stop stays";
}

// The reliability suite's flood on the A1's protocol. A host floods the simulated A1's port
// with noise, truncated commands and commands with a corrupted byte (only bytes the CRC
// covers: the A1's CRC leaves bytes 604-605 of the reserve out), starting before the
// controller connects, so that they reach the decoder; a second host floods the
// controller's port with noise and truncated or corrupted states. Nothing crashes; the
// robot refuses and counts every flooded command by reason and executes only the
// controller's; the controller's side drops and counts every datagram that is not the
// robot's, and the controller stays up or falls to damping with its reason.
TEST(A1Flood, HostilePacketsAreRefusedCountedAndNeverExecuted) {
  test::ScratchDir dir;
  deploy::ExportedPolicy exported(test::exported_shipped_policy(dir));
  test::ServedRobot served(0, {}, deploy::WireProtocol::kUnitreeA1);
  std::atomic<bool> flooding{true};
  std::atomic<uint64_t> sent{0}, sent_to_controller{0};
  const auto command = a1::encode(a1::LowCmd());
  const auto state = a1::encode(a1::LowState());
  // Corrupted bytes only where the CRC looks: the words before the last.
  test::Flood to_robot{
      served.port(), std::vector<uint8_t>(command.begin(), command.end()), command.size() / 4 * 4 - 4, {}};
  std::thread flood([&] { to_robot.run(flooding, sent, 99u); });
  while (sent < 2000) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the flood is on
  deploy::A1Options o = deploy::A1Options::from_config(Config());
  o.local_port = 0;
  o.connect_timeout_s = 5;
  deploy::A1Robot robot(std::make_unique<deploy::UdpA1Transport>("127.0.0.1", served.port(), 0), o);
  deploy::DeployOptions options;
  options.seconds = 4;
  deploy::Controller controller(
      exported.info(), [&](const float* h, float* a) { exported.act(h, a); }, robot, options);
  const nlohmann::json before = robot.log();
  test::Flood to_controller{before["local_port"].get<int>(), std::vector<uint8_t>(state.begin(), state.end()), 0, {}};
  std::thread flood_controller([&] { to_controller.run(flooding, sent_to_controller, 7u); });
  const nlohmann::json log = controller.run();
  flooding = false;
  flood.join();
  flood_controller.join();
  const nlohmann::json link = robot.log();
  const deploy::SimServerStats stats = served.finish();
  uint64_t counted = 0;
  for (const auto& [reason, n] : stats.rejected_by_reason) counted += n;
  std::cout << sent << " flood packets sent to the robot, " << stats.accepted << " commands accepted, "
            << stats.rejected << " refused: " << nlohmann::json(stats.rejected_by_reason).dump() << "; "
            << sent_to_controller << " sent to the controller; link " << link.dump() << "; controller "
            << log["summary"].dump() << "\n";
  EXPECT_EQ(counted, stats.rejected) << "every refused packet has its reason";
  EXPECT_GT(stats.rejected, 1000u) << sent << " sent";
  EXPECT_LE(stats.rejected, sent.load()) << "only the flood was refused";
  for (const char* reason : {"size", "crc"})
    EXPECT_GT(stats.rejected_by_reason.count(reason), 0u) << reason << " reached the decoder";
  EXPECT_GT(stats.rejected_by_reason.count("foreign sender"), 0u) << "once bound, the robot takes only its client";
  EXPECT_GT(link["foreign_datagrams"].get<uint64_t>(), 1000u);
  EXPECT_LE(link["foreign_datagrams"].get<uint64_t>(), sent_to_controller.load());
  EXPECT_EQ(link["states_rejected"], 0) << "the robot's own states are all well-formed";
  const auto& summary = log["summary"];
  EXPECT_TRUE(summary["survived"].get<bool>() || !summary["safety_reason"].is_null()) << log["events"].dump();
  EXPECT_LE(stats.accepted, link["exchanges"].get<uint64_t>() + 20u) << "only the controller's commands";
  EXPECT_GT(stats.accepted, link["exchanges"].get<uint64_t>() / 2) << "the controller kept driving the robot";
}

}  // namespace
}  // namespace ftquad
