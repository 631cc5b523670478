#pragma once
// The Unitree A1's low-level UDP wire format, our own codec of its published layout (no
// Unitree code, no link to their library): the 610-byte command (LowCmd as the A1 library
// sends it) and the 771-byte state (LowState), packed little-endian, each ending in the
// A1's CRC. The structs hold the values in their units (floats; the int16 fixed-point
// fields already scaled); encode and decode do the wire's shortening and scaling.
#include <array>
#include <cstddef>
#include <cstdint>

namespace ftquad::deploy::a1 {

constexpr size_t kCommandSize = 610, kStateSize = 771;
constexpr int kMotors = 20;  // records on the wire; 0-11 are the legs, in ftquad's joint order
constexpr int kDefaultPort = 8007;
constexpr uint8_t kLowLevel = 0xff;
constexpr uint8_t kModeServo = 0x0a, kModeOff = 0x00;
constexpr float kNoPositionTarget = 2.146e9f, kNoVelocityTarget = 16000.0f;
// The SDK's clamp of commanded q per leg joint (hip, thigh, calf), rad.
constexpr std::array<float, 3> kLowerLimit{-0.802f, -1.05f, -2.7f}, kUpperLimit{0.802f, 4.19f, -0.916f};

struct Header {
  uint8_t level_flag = kLowLevel;
  uint16_t comm_version = 0, robot_id = 0;
  uint32_t sn = 0;
  uint8_t bandwidth = 0;
};

struct MotorCmd {
  uint8_t mode = kModeServo;
  float q = kNoPositionTarget, dq = kNoVelocityTarget;
  float tau = 0, kp = 0, kd = 0;  // int16 on the wire: tau x 256, Kp x 32, Kd x 16
  std::array<uint32_t, 3> reserve{};
};

struct LowCmd {
  Header header;
  std::array<MotorCmd, kMotors> motor{};  // default: the SDK's neutral command
  std::array<uint8_t, 12> led{};
  std::array<uint8_t, 40> wireless_remote{};
  uint32_t reserve = 0;
};

struct Imu {
  std::array<float, 4> quaternion{1, 0, 0, 0};  // w, x, y, z
  std::array<float, 3> gyroscope{}, accelerometer{}, rpy{};
  int8_t temperature = 0;
};

struct MotorState {
  uint8_t mode = 0;
  float q = 0, dq = 0;
  int16_t ddq = 0;
  float tau_est = 0;  // int16 on the wire: tauEst x 256
  float q_raw = 0, dq_raw = 0;
  int16_t ddq_raw = 0;
  int8_t temperature = 0;
  std::array<uint32_t, 2> reserve{};
};

struct LowState {
  Header header;
  Imu imu;
  std::array<MotorState, kMotors> motor{};
  std::array<int16_t, 4> foot_force{}, foot_force_est{};
  uint32_t tick = 0;  // the robot's clock, us
  std::array<uint8_t, 40> wireless_remote{};
  uint32_t reserve = 0;
};

// The fixed-point conversion of the wire: truncation toward zero, saturated to int16 (a
// non-finite value gives 0).
int16_t to_fixed(float value, float scale);

std::array<uint8_t, kCommandSize> encode(const LowCmd& c);
std::array<uint8_t, kStateSize> encode(const LowState& s);

enum class WireError { kNone, kSize, kCrc, kLevel, kNotFinite };
const char* wire_error_name(WireError e);  // "size", "crc", "level_flag", "not_finite"
// Checks size, CRC and level flag (and, for a state, that what the controller reads is
// finite) before it fills `out`.
WireError decode(const uint8_t* data, size_t size, LowCmd& out);
WireError decode(const uint8_t* data, size_t size, LowState& out);

// The A1's CRC-32 (polynomial 0x04C11DB7, initial 0xFFFFFFFF, MSB first, no reflection, no
// final XOR) over the first size / 4 - 1 little-endian 32-bit words of a packet.
uint32_t crc(const uint8_t* packet, size_t size);

// The handheld remote, as it arrives in every state's wirelessRemote.
enum Button : uint16_t {  // bit of the 16-bit field at bytes 2-3
  kR1 = 1 << 0,
  kL1 = 1 << 1,
  kStart = 1 << 2,
  kSelect = 1 << 3,
  kR2 = 1 << 4,
  kL2 = 1 << 5,
  kF1 = 1 << 6,
  kF2 = 1 << 7,
  kA = 1 << 8,
  kB = 1 << 9,
  kX = 1 << 10,
  kY = 1 << 11,
  kUp = 1 << 12,
  kRight = 1 << 13,
  kDown = 1 << 14,
  kLeft = 1 << 15,
};
struct Remote {
  uint16_t buttons = 0;
  float lx = 0, rx = 0, ry = 0, l2 = 0, ly = 0;  // sticks, clipped to [-1, 1] (non-finite read as 0)
  bool held(uint16_t chord) const { return (buttons & chord) == chord; }
};
Remote parse_remote(const std::array<uint8_t, 40>& bytes);
std::array<uint8_t, 40> remote_bytes(const Remote& r);

}  // namespace ftquad::deploy::a1
