#include "ftquad/deploy/robots/robot_interface.h"

#include <chrono>

#include "ftquad/common/error.h"

namespace ftquad::deploy {
namespace {

// `to` takes `from`'s value in the other side's representation: float on the wire, double
// here; the mode as its byte; the contacts as bit f for foot f.
template <typename To, typename From>
void carry(To& to, const From& from) {
  to = static_cast<To>(from);
}
template <typename To, typename From, size_t N>
void carry(std::array<To, N>& to, const std::array<From, N>& from) {
  for (size_t i = 0; i < N; ++i) to[i] = static_cast<To>(from[i]);
}
void carry(uint8_t& bits, const std::array<bool, kNumFeet>& contacts) {
  bits = 0;
  for (int f = 0; f < kNumFeet; ++f) bits |= contacts[f] ? (1u << f) : 0u;
}
void carry(std::array<bool, kNumFeet>& contacts, const uint8_t& bits) {
  for (int f = 0; f < kNumFeet; ++f) contacts[f] = bits & (1u << f);
}

// Each packet field beside the field that it carries: to_packet and from_packet walk this
// one list, f(packet's, robot side's).
template <typename Packet, typename State, typename F>  // [const] StatePacket, [const] RobotState
void state_fields(Packet& p, State& s, F&& f) {
  f(p.tick, s.tick), f(p.mode, s.mode), f(p.q, s.q), f(p.qdot, s.qdot), f(p.quat, s.quat), f(p.gyro, s.gyro),
      f(p.accel, s.accel), f(p.foot_force, s.foot_force), f(p.contacts, s.contacts), f(p.position, s.position),
      f(p.velocity, s.velocity), f(p.command_seq, s.command_seq), f(p.rejected_commands, s.rejected_commands);
}
template <typename Packet, typename Command, typename F>  // [const] CommandPacket, [const] MotorCommand
void command_fields(Packet& p, Command& c, F&& f) {
  f(p.mode, c.mode), f(p.q, c.q), f(p.qdot, c.qdot), f(p.kp, c.kp), f(p.kd, c.kd), f(p.tau, c.tau);
}

const auto to_wire = [](auto& packet_field, const auto& field) { carry(packet_field, field); };
const auto from_wire = [](const auto& packet_field, auto& field) { carry(field, packet_field); };

}  // namespace

MotorCommand MotorCommand::damping() {
  MotorCommand c;
  c.mode = RobotMode::kDamping;
  return c;
}

StatePacket to_packet(const RobotState& s, uint32_t seq) {
  StatePacket p;
  p.seq = seq;
  state_fields(p, s, to_wire);
  return p;
}

RobotState from_packet(const StatePacket& p) {
  RobotState s;
  state_fields(p, s, from_wire);
  return s;
}

CommandPacket to_packet(const MotorCommand& c, uint32_t seq) {
  CommandPacket p;
  p.seq = seq;
  command_fields(p, c, to_wire);
  return p;
}

MotorCommand from_packet(const CommandPacket& p) {
  MotorCommand c;
  command_fields(p, c, from_wire);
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
  throw InputError(
      "no valid state from the robot at " + url + " within " + std::to_string(timeout_s).substr(0, 3) +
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
    if (from != robot_ || decode(buffer, static_cast<size_t>(n), p, auth_) != PacketError::kNone ||
        (have_tick_ && p.tick <= last_tick_)) {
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
