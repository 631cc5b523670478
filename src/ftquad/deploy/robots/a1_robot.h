#pragma once
// The Unitree A1 as a controller's robot (`--robot unitree-a1://HOST[:PORT]`). Two loops: the
// controller's 50 Hz policy, and this backend's send loop at the robot's rate (500 Hz by
// default) that sends the newest PD target and reads the state each command answers. The
// SDK's safety is part of it: commanded q clamped to the A1's limits, and the power
// protection, which latches damping and reports a fault. States that fail the CRC, have the
// wrong size or level flag, or hold non-finite values are refused, counted by reason, and
// never reach the controller.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/deploy/robots/robot_interface.h"
#include "ftquad/deploy/robots/sim_robot.h"
#include "ftquad/deploy/wire/unitree_a1.h"
#include "ftquad/robot/power_guard.h"

namespace ftquad::deploy {

// configs/defaults.yaml's unitree_a1 keys (docs/deploy.md).
struct A1Options {
  // unitree_a1.* (defaults: configs/defaults.yaml)
  double rate_hz{};                // the send loop
  double foot_force_threshold{};   // footForce reading over which a foot counts as in contact
  int power_factor{};              // power limit 1000 W x factor / 10, as the SDK's factor 1-10
  double damping_kd{};             // N m s / rad of the damping command
  int local_port{};                // the SDK's; 0: any free port
  double connect_timeout_s = 1.5;  // not a config key
  static A1Options from_config(const Config& config);
};

// "unitree-a1://HOST[:PORT]" (port 8007 when left out) -> host and port; InputError naming
// what is wrong. There is no default host: the robot's address is used only when given.
std::pair<std::string, int> parse_a1_url(const std::string& url);

// Controller side: what the state says, and the command for a MotorCommand (legs 0-11 with
// q clamped to the A1's limits, damping as Kp 0 with damping_kd toward zero velocity; motors
// 12-19 neutral).
RobotState to_robot_state(const a1::LowState& s, double foot_force_threshold);
a1::LowCmd to_low_cmd(const MotorCommand& c, double damping_kd);
// Robot side (simrobot and --dry-run): the command's PD, and a state from the simulation.
MotorCommand from_low_cmd(const a1::LowCmd& c);
a1::LowState to_low_state(const RobotState& s, double time_s);

// The SDK's power protection on each state (robot/power_guard.h), power from tauEst x dq:
// past 5 states it trips, and stays tripped.
class PowerProtection {
 public:
  explicit PowerProtection(double limit_w) : guard_(limit_w, 5) {}
  std::optional<SafetyEvent> check(const RobotState& s);  // the event when this state trips it
  double limit_w() const { return guard_.limit_w(); }
  double peak_w() const { return peak_w_; }

 private:
  PowerGuard guard_;
  double peak_w_ = 0;
  bool tripped_ = false;
};

// What the send loop needs of a robot's wire format (the A1's here, the Go2's in
// go2_robot.h): the command for a target, a state read trusting nothing, and for the dry
// run's simulated robot the other side of both.
class LowLevelWire {
 public:
  virtual ~LowLevelWire() = default;
  virtual std::vector<uint8_t> command(const MotorCommand& c) const = 0;
  // nullptr when the state is accepted (`out` filled), else why it is refused ("crc", ...).
  virtual const char* state(const uint8_t* data, size_t size, RobotState& out) const = 0;
  // The robot's side: the PD a command asks (damping when it does not decode), a state's bytes.
  virtual MotorCommand robot_command(const uint8_t* data, size_t size) const = 0;
  virtual std::vector<uint8_t> robot_state(const RobotState& s, double time_s) const = 0;
  // A command's legs (mode, q, kp, kd of motors 0-11) and bytes, for the dry run's log.
  virtual nlohmann::json describe(const std::vector<uint8_t>& command) const = 0;
};

class A1Wire : public LowLevelWire {
 public:
  A1Wire(double damping_kd, double foot_force_threshold)
      : damping_kd_(damping_kd), foot_force_threshold_(foot_force_threshold) {}
  std::vector<uint8_t> command(const MotorCommand& c) const override;
  const char* state(const uint8_t* data, size_t size, RobotState& out) const override;
  MotorCommand robot_command(const uint8_t* data, size_t size) const override;
  std::vector<uint8_t> robot_state(const RobotState& s, double time_s) const override;
  nlohmann::json describe(const std::vector<uint8_t>& command) const override;

 private:
  double damping_kd_, foot_force_threshold_;
};

// The send loop's logic, one exchange at a time, with no socket or clock (tests drive it).
class LowLevelLink {
 public:
  LowLevelLink(std::shared_ptr<const LowLevelWire> wire, double power_limit_w)
      : wire_(std::move(wire)), power_(power_limit_w) {}
  void set_target(const MotorCommand& c) {
    if (!damped_) target_ = c;
  }
  // From now on only damping goes out, whatever target comes (the controller's end, a fault).
  void damp() {
    target_ = MotorCommand::damping();
    damped_ = true;
  }
  bool damped() const { return damped_; }
  std::vector<uint8_t> next_command() const { return wire_->command(target_); }
  // A message from the robot: checked, counted, power-protected, kept as the newest state.
  void receive(const uint8_t* data, size_t size);
  std::optional<RobotState> take_state();
  const std::optional<SafetyEvent>& fault() const { return fault_; }
  uint64_t accepted() const { return accepted_; }
  uint64_t rejected() const { return rejected_; }
  const std::map<std::string, uint64_t>& rejected_by_reason() const { return rejected_by_reason_; }
  double peak_power_w() const { return power_.peak_w(); }
  double power_limit_w() const { return power_.limit_w(); }

 private:
  std::shared_ptr<const LowLevelWire> wire_;
  PowerProtection power_;
  MotorCommand target_ = MotorCommand::damping();
  bool damped_ = false;
  std::optional<RobotState> newest_;
  std::optional<SafetyEvent> fault_;
  uint64_t accepted_ = 0, rejected_ = 0;
  std::map<std::string, uint64_t> rejected_by_reason_;
};

// The A1's link: its wire, and the SDK's limit of 1000 W x power_factor / 10.
class A1Link : public LowLevelLink {
 public:
  explicit A1Link(const A1Options& o)
      : LowLevelLink(std::make_shared<A1Wire>(o.damping_kd, o.foot_force_threshold), 1000.0 * o.power_factor / 10) {}
};

// Where the bytes go: the robot (the A1 over UDP, the Go2 over DDS), or (--dry-run) a
// simulated robot in-process that answers like the robot and puts nothing on the network.
class A1Transport {
 public:
  virtual ~A1Transport() = default;
  virtual void send(const std::vector<uint8_t>& bytes) = 0;
  // Waits up to timeout_s for one message; its size, or -1 when none came.
  virtual long receive(uint8_t* buffer, size_t capacity, double timeout_s) = 0;
  virtual std::string describe() const = 0;
  virtual nlohmann::json log() const = 0;  // an object merged into the robot's log
};

class UdpA1Transport : public A1Transport {
 public:
  UdpA1Transport(const std::string& host, int port, int local_port);
  void send(const std::vector<uint8_t>& bytes) override;
  long receive(uint8_t* buffer, size_t capacity, double timeout_s) override;
  std::string describe() const override { return address_; }
  nlohmann::json log() const override { return {{"foreign_datagrams", foreign_}, {"local_port", socket_.port()}}; }

 private:
  UdpSocket socket_;
  Endpoint robot_;
  std::string address_;
  uint64_t foreign_ = 0;  // datagrams from any address but the robot's, dropped
};

// The dry run's robot: the simulated one, answering each command with one state through
// `wire`'s robot side, in-process.
class DryRunTransport : public A1Transport {
 public:
  DryRunTransport(SimRobot& sim, double rate_hz, std::string address, std::shared_ptr<const LowLevelWire> wire);
  void send(const std::vector<uint8_t>& bytes) override;
  long receive(uint8_t* buffer, size_t capacity, double timeout_s) override;
  std::string describe() const override { return address_ + " (dry run)"; }
  nlohmann::json log() const override;  // dry_run: what would have been sent

 private:
  SimRobot& sim_;
  int steps_per_command_;
  std::string address_;
  std::shared_ptr<const LowLevelWire> wire_;
  std::optional<std::vector<uint8_t>> reply_;
  std::vector<uint8_t> first_, last_;
  uint64_t not_sent_ = 0;
};

// The send loop's own settings, and what its connection error says.
struct LoopOptions {
  double rate_hz{};
  double connect_timeout_s{};
  std::string robot;  // "the A1"
  std::string hint;   // what to check when no state comes
};

// A robot driven by a send loop at its own rate (the A1, the Go2): each exchange sends the
// newest target and waits, until the next slot, for a state.
class LowLevelRobot : public RobotInterface {
 public:
  // Starts the send loop (damping until the first target) and waits for the first valid
  // state; none within connect_timeout_s is an InputError naming the address.
  LowLevelRobot(std::unique_ptr<A1Transport> transport, LowLevelLink link, const LoopOptions& options);
  ~LowLevelRobot() override;  // sends damping for a few exchanges, then stops the loop
  std::optional<RobotState> poll() override;
  void send(const MotorCommand& command) override;
  uint64_t rejected_packets() const override;
  std::optional<SafetyEvent> fault() const override;
  bool odometry() const override { return false; }
  // The send loop's figures: jitter, reply latency, misses, refused states by reason, power.
  nlohmann::json log() const;

 private:
  void loop();
  void stop();
  std::unique_ptr<A1Transport> transport_;
  LoopOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable first_state_;
  LowLevelLink link_;
  std::atomic<bool> stopping_{false};
  uint64_t exchanges_ = 0, damped_exchanges_ = 0, missed_replies_ = 0, overruns_ = 0;
  std::vector<float> late_us_, latency_us_;
  std::thread thread_;
};

class A1Robot : public LowLevelRobot {
 public:
  A1Robot(std::unique_ptr<A1Transport> transport, const A1Options& options);
};

}  // namespace ftquad::deploy
