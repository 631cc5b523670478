#pragma once
// ftquad's robot protocol over UDP: fixed-size little-endian packets, each framed as
//   magic (u32) | version (u16) | seq (u32) | body | crc32 (u32, IEEE, of every byte before it)
//   [| HMAC-SHA-256 tag (32 bytes, of every byte before it) when both sides hold a key]
// State packets go robot -> controller, command packets controller -> robot, velocity packets
// from a driver (a script, a joystick bridge) to a command policy's controller. Decoding trusts
// nothing: size, magic, version, checksum and finiteness are checked before a value is used.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ftquad/deploy/wire/packet_auth.h"
#include "ftquad/robot/robot.h"

namespace ftquad::deploy {

constexpr uint32_t kStateMagic = 0x53515446;     // bytes "FTQS"
constexpr uint32_t kCommandMagic = 0x43515446;   // bytes "FTQC"
constexpr uint32_t kVelocityMagic = 0x56515446;  // bytes "FTQV"
constexpr uint16_t kProtocolVersion = 1;
// Robots refuse q targets beyond their joint range widened by this much (rad); further out a
// target adds nothing, since the torque limit saturates first at the A1's gains.
constexpr double kTargetMargin = 2.0;

// What the robot reports each physics tick.
struct StatePacket {
  uint32_t seq = 0;
  uint64_t tick = 0;  // robot physics steps since it started
  uint8_t mode = 0;   // RobotMode the robot is in
  std::array<float, kNumJoints> q{}, qdot{};
  std::array<float, 4> quat{1, 0, 0, 0};        // IMU orientation, body to world (w, x, y, z)
  std::array<float, 3> gyro{}, accel{};         // body frame, rad/s and m/s^2 (accelerometer: specific force)
  std::array<float, kNumFeet> foot_force{};     // N, normal force of each foot on the ground
  uint8_t contacts = 0;                         // bit f: foot f touches the ground
  std::array<float, 3> position{}, velocity{};  // world frame odometry (the simulator's ground truth)
  uint32_t command_seq = 0;                     // seq of the last command accepted
  uint32_t rejected_commands = 0;               // command packets rejected so far
};

enum class RobotMode : uint8_t {
  kWaiting = 0,  // no command yet
  kPd = 1,       // applying commands
  kDamping = 2,  // damping only (asked for, or commands lost)
};

// What the controller asks for: per joint tau = kp (q - q_meas) + kd (qdot - qdot_meas) + tau_ff.
struct CommandPacket {
  uint32_t seq = 0;
  uint8_t mode = static_cast<uint8_t>(RobotMode::kPd);  // kPd, or kDamping to ask for damping only
  std::array<float, kNumJoints> q{}, qdot{}, kp{}, kd{}, tau{};
};

// What a driver asks of a command policy (`ftquad deploy --command-udp`): body-frame vx, vy
// (m/s) and the yaw rate (rad/s), or a stop (a zero command whatever the values say).
enum class VelocityMode : uint8_t { kStop = 0, kWalk = 1 };
struct VelocityPacket {
  uint32_t seq = 0;
  uint8_t mode = static_cast<uint8_t>(VelocityMode::kWalk);
  float vx = 0, vy = 0, yaw_rate = 0;
};

constexpr size_t kHeaderSize = 4 + 2 + 4, kChecksumSize = 4;
// Sizes without a tag.
constexpr size_t kStateSize =
    kHeaderSize + 8 + 1 + 4 * (2 * kNumJoints + 4 + 3 + 3 + kNumFeet) + 1 + 4 * 6 + 4 + 4 + kChecksumSize;
constexpr size_t kCommandSize = kHeaderSize + 1 + 4 * 5 * kNumJoints + kChecksumSize;
constexpr size_t kVelocitySize = kHeaderSize + 1 + 4 * 3 + kChecksumSize;

enum class PacketError { kNone, kSize, kMac, kMagic, kVersion, kChecksum, kNotFinite, kMode };
const char* packet_error_name(PacketError e);

// With a keyed `auth` the packet carries its tag, and decode checks it before reading anything.
std::vector<uint8_t> encode(const StatePacket& p, const PacketAuth& auth = {});
std::vector<uint8_t> encode(const CommandPacket& p, const PacketAuth& auth = {});
std::vector<uint8_t> encode(const VelocityPacket& p, const PacketAuth& auth = {});
PacketError decode(const uint8_t* data, size_t size, StatePacket& out, const PacketAuth& auth = {});
PacketError decode(const uint8_t* data, size_t size, CommandPacket& out, const PacketAuth& auth = {});
PacketError decode(const uint8_t* data, size_t size, VelocityPacket& out, const PacketAuth& auth = {});

uint32_t crc32(const uint8_t* data, size_t size);

}  // namespace ftquad::deploy
