// Deployment: the robot protocol's packets and keys, and JSON histories.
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
  EXPECT_EQ(deploy::decode(bytes.data(), bytes.size(), cb), deploy::PacketError::kSize)
      << "a state packet is no command";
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
  for (int j = 0; j < kNumJoints; ++j)
    c.q[j] = 0.125 * j, c.qdot[j] = -0.25 * j, c.kp[j] = 20 + j, c.kd[j] = 0.5, c.tau[j] = j - 6;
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
  EXPECT_EQ(deploy::decode(tagged.data(), tagged.size(), out), deploy::PacketError::kSize)
      << "a receiver without the key";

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

TEST(History, JsonHistoriesAreReadOldestFirstAndOnlyAsFiniteFloats) {
  using deploy::parse_history;
  EXPECT_EQ(parse_history("{\"history\": [[1, 2], [3, -4.5]]}", "h", 2, 2), (std::vector<float>{1, 2, 3, -4.5f}));
  // 1e300 is valid JSON but no float: it would reach the policy as infinity.
  for (const char* bad :
       {"{\"history\": [[1e300, 0], [0, 0]]}", "{\"history\": [[1, 2]]}", "{\"history\": [[1, 2], [3]]}",
        "{\"history\": [[1, 2], [3, \"4\"]]}", "[[1, 2], [3, 4]]", "{\"history\": [[1, 2], [3, 4]"})
    EXPECT_THROW(parse_history(bad, "h", 2, 2), InputError) << bad;
}

}  // namespace
}  // namespace ftquad
