#pragma once
// The controller's view of a robot: read the newest state, send a command. Backends: the
// simulated robot in-process (SimRobot, stepped by each command) and UDP (UdpRobot: any
// robot, or `ftquad simrobot`, that speaks wire/ftquad_protocol.h).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ftquad/deploy/robots/safety_event.h"
#include "ftquad/deploy/wire/ftquad_protocol.h"
#include "ftquad/deploy/wire/udp.h"
#include "ftquad/deploy/wire/unitree_a1.h"

namespace ftquad::deploy {

struct RobotState {
  uint64_t tick = 0;
  RobotMode mode = RobotMode::kWaiting;
  std::array<double, kNumJoints> q{}, qdot{};
  std::array<double, kNumJoints> tau_est{};   // N m, the motors' own estimate (not in ftquad's protocol)
  std::array<double, 4> quat{1, 0, 0, 0};     // body to world (w, x, y, z)
  std::array<double, 3> gyro{}, accel{};      // body frame
  std::array<double, kNumFeet> foot_force{};  // N
  std::array<bool, kNumFeet> contacts{};
  std::array<double, 3> position{}, velocity{};     // world frame odometry
  uint32_t command_seq = 0, rejected_commands = 0;  // the robot's count of commands it refused
  std::optional<a1::Remote> remote;                 // the A1's handheld remote, where the robot has one
};

// tau = kp (q - q_meas) + kd (qdot - qdot_meas) + tau, per joint; kDamping: the robot's own
// damping only (the fields are ignored).
struct MotorCommand {
  RobotMode mode = RobotMode::kPd;
  std::array<double, kNumJoints> q{}, qdot{}, kp{}, kd{}, tau{};
  static MotorCommand damping();
};

StatePacket to_packet(const RobotState& s, uint32_t seq);
RobotState from_packet(const StatePacket& p);
CommandPacket to_packet(const MotorCommand& c, uint32_t seq);
MotorCommand from_packet(const CommandPacket& p);

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // The newest state that arrived since the last call, if any.
  virtual std::optional<RobotState> poll() = 0;
  virtual void send(const MotorCommand& command) = 0;
  // State packets this side refused (malformed or out of order).
  virtual uint64_t rejected_packets() const { return 0; }
  // A fault the robot's link found on its own (the A1's power protection); from then on the
  // link sends only damping, and the controller's supervisor trips with it.
  virtual std::optional<SafetyEvent> fault() const { return std::nullopt; }
  // Whether a state's position and velocity are the robot's: the A1's and the Go2's low-level
  // states carry none (they read 0), so the distance walked is unknown there.
  virtual bool odometry() const { return true; }
};

// A robot at udp://HOST:PORT. Connecting sends damping commands (which also tell the robot
// where to stream its state) until a valid state arrives; none within `timeout_s` is an
// InputError naming the address. State counts only from the robot's address (and with a
// keyed `auth`, only with the key's tag).
class UdpRobot : public RobotInterface {
 public:
  explicit UdpRobot(const std::string& url, double timeout_s = 1.5, PacketAuth auth = {});
  ~UdpRobot() override;  // asks for damping: however the controller ends, the last target does not stay
  std::optional<RobotState> poll() override;
  void send(const MotorCommand& command) override;
  uint64_t rejected_packets() const override { return rejected_; }
  int local_port() const { return socket_.port(); }  // where the robot's state arrives

 private:
  std::optional<RobotState> receive(double timeout_s);
  UdpSocket socket_;
  Endpoint robot_;
  PacketAuth auth_;
  uint32_t seq_ = 0;
  uint64_t last_tick_ = 0, rejected_ = 0;
  bool have_tick_ = false;
  std::optional<RobotState> pending_;  // the state that answered the connection
};

}  // namespace ftquad::deploy
