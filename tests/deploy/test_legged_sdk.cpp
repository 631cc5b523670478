// Unitree's own binding of its UDP SDK (PyPI's unitree-legged-sdk in build/venv, driven by
// tests/deploy/legged_sdk_peer.py) as a second reference: its Safety for the A1 against the A1
// backend's position limits and power protection, and the Go1's datagrams as its UDP sends and
// accepts them against our CRC. Every datagram goes to 127.0.0.1.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "ftquad/deploy/robots/a1_robot.h"
#include "ftquad/deploy/wire/unitree_a1.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::MotorCommand;
namespace a1 = deploy::a1;

struct PeerRun {
  int code;
  std::string output;
  nlohmann::json result;  // what the peer wrote (the vendor's library prints to stdout itself)
};

PeerRun run_peer(const std::string& python, const std::string& args, const test::ScratchDir& dir) {
  const std::string out = (dir.path / "peer.json").string();
  const auto r = test::ftquad_command(python + " " + test::source_path("tests/deploy/legged_sdk_peer.py") + " " + args +
                                      " " + out);
  std::ifstream in(out);
  return {r.code, r.output, in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json()};
}

uint32_t le32(const std::vector<uint8_t>& b, size_t at) {
  return b[at] | b[at + 1] << 8 | b[at + 2] << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
}

constexpr const char* kNoVendorSdk = "no unitree_legged_sdk in build/venv (scripts/setup.sh with FTQUAD_TEST=1)";

// Both ways: the vendor's PositionLimit of random leg targets (inside, beyond and on the
// limits) is exactly the q our commands carry, and its PositionLimit of our commands' bytes
// changes no q that has a stiffness (the damping command's "no position target" has Kp 0).
TEST(A1VendorSafety, PositionLimitEqualsOursOnRandomTargetsBothWays) {
  const std::string python = test::venv_python_with("unitree_legged_sdk.robot_interface");
  if (python.empty()) GTEST_SKIP() << kNoVendorSdk;
  test::ScratchDir dir;
  const PeerRun limits = run_peer(python, "limits 7 2000", dir);
  ASSERT_EQ(limits.code, 0) << limits.output;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(limits.result["lower"][k].get<float>(), a1::kLowerLimit[k]);
    EXPECT_EQ(limits.result["upper"][k].get<float>(), a1::kUpperLimit[k]);
  }
  const deploy::A1Wire wire(3.0, 20.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> kp(1, 100), kd(0, 5);
  nlohmann::json ours = nlohmann::json::array();
  int clamped = 0, kept = 0;
  for (const auto& c : limits.result["cases"]) {
    MotorCommand m;
    for (int j = 0; j < kNumJoints; ++j) m.q[j] = c["q"][j].get<double>(), m.kp[j] = kp(rng), m.kd[j] = kd(rng);
    const a1::LowCmd low = deploy::to_low_cmd(m, 3.0);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_EQ(low.motor[j].q, c["limited"][j].get<float>()) << "leg " << j << " target " << c["q"][j];
      (low.motor[j].q == c["q"][j].get<float>() ? kept : clamped)++;
    }
    ours.push_back(wire.command(m));
  }
  EXPECT_GT(clamped, 4000);
  EXPECT_GT(kept, 4000);
  ours.push_back(wire.command(MotorCommand::damping()));
  const PeerRun fixed = run_peer(python, "fixed-points " + dir.write("ours.json", ours.dump()), dir);
  ASSERT_EQ(fixed.code, 0) << fixed.output;
  for (const auto& change : fixed.result)
    EXPECT_EQ(change["kp"].get<double>(), 0.0) << "the vendor would move our target: " << change;
}

// The vendor's PowerProtect and ours (A1Link on our encoding of the same states) stop on the
// same state of every sequence, or neither does: random sequences with every state at least 2%
// from the limit (the vendor sums float32, we double), at each power_factor 1-10, and the
// boundary (exactly at the limit: never; one float step of dq above it: the 6th state).
TEST(A1VendorSafety, PowerProtectionTripsOnTheVendorsStateOnRandomSequences) {
  const std::string python = test::venv_python_with("unitree_legged_sdk.robot_interface");
  if (python.empty()) GTEST_SKIP() << kNoVendorSdk;
  test::ScratchDir dir;
  const PeerRun power = run_peer(python, "power 11 300", dir);
  ASSERT_EQ(power.code, 0) << power.output;
  int tripped = 0, held = 0;
  for (size_t i = 0; i < power.result.size(); ++i) {
    const auto& seq = power.result[i];
    deploy::A1Options options = deploy::A1Options::from_config(Config());
    options.power_factor = seq["factor"].get<int>();
    deploy::A1Link link(options);
    int ours = -1, vendor = -1;
    for (size_t k = 0; k < seq["vendor"].size(); ++k) {
      a1::LowState s;
      for (int m = 0; m < a1::kMotors; ++m)
        s.motor[m].tau_est = seq["tau_est"][k][m].get<float>(), s.motor[m].dq = seq["dq"][k][m].get<float>();
      const auto bytes = a1::encode(s);
      link.receive(bytes.data(), bytes.size());
      if (ours < 0 && link.fault()) ours = static_cast<int>(k);
      if (vendor < 0 && seq["vendor"][k].get<int>() == -1) vendor = static_cast<int>(k);
    }
    EXPECT_EQ(link.rejected(), 0u);
    EXPECT_EQ(ours, vendor) << "sequence " << i << ", power_factor " << seq["factor"] << " (-1: no stop)";
    if (ours >= 0) {
      EXPECT_EQ(link.fault()->reason, "power_protection");
    }
    (vendor >= 0 ? tripped : held)++;
  }
  EXPECT_GT(tripped, 60);
  EXPECT_GT(held, 60);
}

// The vendor's UDP (the v3.8 SDK's, the Go1's format) on loopback: the peer checks its 614-byte
// commands against docs/deploy.md's layout byte for byte and has it accept 807-byte states of
// that layout and refuse them with the CRC spoiled; here, each CRC on the wire is our A1 CRC.
TEST(Go1VendorWire, TheVendorsDatagramsCarryOurA1CrcAndTheDocumentedLayout) {
  const std::string python = test::venv_python_with("unitree_legged_sdk.robot_interface");
  if (python.empty()) GTEST_SKIP() << kNoVendorSdk;
  test::ScratchDir dir;
  const PeerRun go1 = run_peer(python, "go1 5 50", dir);
  ASSERT_EQ(go1.code, 0) << go1.output << go1.result.dump();
  const auto commands = go1.result["commands"].get<std::vector<std::vector<uint8_t>>>();
  const auto states = go1.result["states_accepted"].get<std::vector<std::vector<uint8_t>>>();
  ASSERT_EQ(commands.size(), 50u);
  ASSERT_EQ(states.size(), 50u);
  EXPECT_EQ(go1.result["spoiled_refused"].get<int>(), 50);
  for (const auto& c : commands) {
    ASSERT_EQ(c.size(), 614u);
    EXPECT_EQ((std::vector<uint8_t>{c[0], c[1], c[2]}), (std::vector<uint8_t>{0xfe, 0xef, 0xff}));
    EXPECT_EQ(le32(c, 610), a1::crc(c.data(), c.size())) << "the vendor's CRC is the A1's, not scrambled";
  }
  for (const auto& s : states) {
    ASSERT_EQ(s.size(), 807u);
    EXPECT_EQ(le32(s, 803), a1::crc(s.data(), s.size())) << "the vendor accepted a state with our CRC";
  }
}

}  // namespace
}  // namespace ftquad
