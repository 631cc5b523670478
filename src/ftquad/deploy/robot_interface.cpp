#include "ftquad/deploy/robot_interface.h"

#include <chrono>

#include "ftquad/common/error.h"

namespace ftquad::deploy {
namespace {

template <typename To, typename From, size_t N>
std::array<To, N> cast(const std::array<From, N>& v) {
  std::array<To, N> out{};
  for (size_t i = 0; i < N; ++i) out[i] = static_cast<To>(v[i]);
  return out;
}

}  // namespace

MotorCommand MotorCommand::damping() {
  MotorCommand c;
  c.mode = RobotMode::kDamping;
  return c;
}

StatePacket to_packet(const RobotState& s, uint32_t seq) {
  StatePacket p;
  p.seq = seq;
  p.tick = s.tick;
  p.mode = static_cast<uint8_t>(s.mode);
  p.q = cast<float>(s.q);
  p.qdot = cast<float>(s.qdot);
  p.quat = cast<float>(s.quat);
  p.gyro = cast<float>(s.gyro);
  p.accel = cast<float>(s.accel);
  p.foot_force = cast<float>(s.foot_force);
  for (int f = 0; f < kNumFeet; ++f) p.contacts |= s.contacts[f] ? (1u << f) : 0u;
  p.position = cast<float>(s.position);
  p.velocity = cast<float>(s.velocity);
  p.command_seq = s.command_seq;
  p.rejected_commands = s.rejected_commands;
  return p;
}

RobotState from_packet(const StatePacket& p) {
  RobotState s;
  s.tick = p.tick;
  s.mode = static_cast<RobotMode>(p.mode);
  s.q = cast<double>(p.q);
  s.qdot = cast<double>(p.qdot);
  s.quat = cast<double>(p.quat);
  s.gyro = cast<double>(p.gyro);
  s.accel = cast<double>(p.accel);
  s.foot_force = cast<double>(p.foot_force);
  for (int f = 0; f < kNumFeet; ++f) s.contacts[f] = p.contacts & (1u << f);
  s.position = cast<double>(p.position);
  s.velocity = cast<double>(p.velocity);
  s.command_seq = p.command_seq;
  s.rejected_commands = p.rejected_commands;
  return s;
}

CommandPacket to_packet(const MotorCommand& c, uint32_t seq) {
  CommandPacket p;
  p.seq = seq;
  p.mode = static_cast<uint8_t>(c.mode);
  p.q = cast<float>(c.q);
  p.qdot = cast<float>(c.qdot);
  p.kp = cast<float>(c.kp);
  p.kd = cast<float>(c.kd);
  p.tau = cast<float>(c.tau);
  return p;
}

MotorCommand from_packet(const CommandPacket& p) {
  MotorCommand c;
  c.mode = static_cast<RobotMode>(p.mode);
  c.q = cast<double>(p.q);
  c.qdot = cast<double>(p.qdot);
  c.kp = cast<double>(p.kp);
  c.kd = cast<double>(p.kd);
  c.tau = cast<double>(p.tau);
  return c;
}

UdpRobot::UdpRobot(const std::string& url, double timeout_s, PacketAuth auth)
    : socket_("0.0.0.0", 0), robot_(parse_udp_url(url)), auth_(std::move(auth)) {
  using clock = std::chrono::steady_clock;
  const auto give_up = clock::now() + std::chrono::duration<double>(timeout_s);
  while (clock::now() < give_up) {
    send(MotorCommand::damping());
    pending_ = receive(0.1);
    if (pending_) return;
  }
  throw InputError("no valid state from the robot at " + url + " within " + std::to_string(timeout_s).substr(0, 3) +
                   " s (is `ftquad simrobot` or the robot running there, free of another controller, with the same --key-file?)");
}

UdpRobot::~UdpRobot() { send(MotorCommand::damping()); }

std::optional<RobotState> UdpRobot::receive(double timeout_s) {
  std::optional<RobotState> newest;
  uint8_t buffer[2 * kStateSize + PacketAuth::kTagSize];
  Endpoint from;
  for (double wait = timeout_s;; wait = 0) {
    const long n = socket_.receive(buffer, sizeof(buffer), wait, &from);
    if (n < 0) return newest;
    StatePacket p;
    // Only the robot's address, well-formed packets and a tick that moves forward count.
    if (from != robot_ || decode(buffer, static_cast<size_t>(n), p, auth_) != PacketError::kNone || (have_tick_ && p.tick <= last_tick_)) {
      ++rejected_;
      continue;
    }
    last_tick_ = p.tick;
    have_tick_ = true;
    newest = from_packet(p);
  }
}

std::optional<RobotState> UdpRobot::poll() {
  auto newest = receive(0);
  if (!newest) newest = pending_;
  pending_.reset();
  return newest;
}

void UdpRobot::send(const MotorCommand& command) { socket_.send_to(robot_, encode(to_packet(command, ++seq_), auth_)); }

}  // namespace ftquad::deploy
