#include "ftquad/deploy/robots/a1_robot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/common/percentile.h"
#include "ftquad/deploy/robots/realtime.h"
#include "ftquad/deploy/robots/unitree_fields.h"

namespace ftquad::deploy {
namespace {

constexpr int kLegs = kNumJoints;
constexpr int kFinalDampingExchanges = 10;  // on the way out: 20 ms of damping at 500 Hz
constexpr size_t kTimingSamples = 1 << 19;  // about 17 min at 500 Hz; later exchanges are counted only

nlohmann::json spread(const std::vector<float>& samples) {
  if (samples.empty()) return nullptr;
  const std::vector<double> v(samples.begin(), samples.end());
  return {{"p50", percentile(v, 50)}, {"p99", percentile(v, 99)}, {"max", *std::max_element(v.begin(), v.end())}};
}

}  // namespace

A1Options A1Options::from_config(const Config& config) {
  A1Options o;
  config.read("unitree_a1", {{"rate_hz", o.rate_hz},
                             {"foot_force_threshold", o.foot_force_threshold},
                             {"power_factor", o.power_factor},
                             {"damping_kd", o.damping_kd},
                             {"local_port", o.local_port}});
  if (!(o.rate_hz >= 50 && o.rate_hz <= 2000))
    throw InputError("unitree_a1.rate_hz must be within 50..2000 Hz, got " + std::to_string(o.rate_hz));
  if (!(o.foot_force_threshold >= 0))
    throw InputError("unitree_a1.foot_force_threshold must not be negative, got " +
                     std::to_string(o.foot_force_threshold));
  if (o.power_factor < 1 || o.power_factor > 10)
    throw InputError("unitree_a1.power_factor must be within 1..10, got " + std::to_string(o.power_factor));
  if (!(o.damping_kd >= 0 && o.damping_kd <= SimRobot::kMaxKd))
    throw InputError("unitree_a1.damping_kd must be within 0..20, got " + std::to_string(o.damping_kd));
  if (o.local_port < 0 || o.local_port > 65535)
    throw InputError("unitree_a1.local_port must be within 0..65535, got " + std::to_string(o.local_port));
  return o;
}

std::pair<std::string, int> parse_a1_url(const std::string& url) {
  return parse_host_port(url, "unitree-a1://", a1::kDefaultPort);
}

RobotState to_robot_state(const a1::LowState& s, double foot_force_threshold) {
  return unitree::robot_state_of(s, foot_force_threshold);
}

a1::LowCmd to_low_cmd(const MotorCommand& c, double damping_kd) {
  a1::LowCmd low;  // motors 12-19 stay neutral
  for (int j = 0; j < kLegs; ++j) {
    a1::MotorCmd& m = low.motor[j];
    if (c.mode == RobotMode::kPd) {
      m.q = std::clamp(static_cast<float>(c.q[j]), a1::kLowerLimit[j % 3], a1::kUpperLimit[j % 3]);
      m.dq = static_cast<float>(c.qdot[j]);
      m.kp = static_cast<float>(c.kp[j]);
      m.kd = static_cast<float>(c.kd[j]);
      m.tau = static_cast<float>(c.tau[j]);
    } else {
      m.dq = 0;
      m.kd = static_cast<float>(damping_kd);
    }
  }
  return low;
}

MotorCommand from_low_cmd(const a1::LowCmd& low) { return unitree::motor_command_of(low, a1::kModeServo); }

a1::LowState to_low_state(const RobotState& r, double time_s) {
  a1::LowState s;
  unitree::fill_from_robot(r, a1::kModeServo, s);
  s.tick = static_cast<uint32_t>(std::llround(time_s * 1e6) & 0xffffffffULL);
  return s;
}

std::optional<SafetyEvent> PowerProtection::check(const RobotState& s) {
  double power = 0;
  for (int j = 0; j < kLegs; ++j) power += std::abs(s.tau_est[j] * s.qdot[j]);
  peak_w_ = std::max(peak_w_, power);
  if (!guard_.over(power) || tripped_) return std::nullopt;
  tripped_ = true;
  std::ostringstream detail;
  detail << "motor power " << power << " W over the limit of " << guard_.limit_w() << " W for " << guard_.counter()
         << " states";
  return SafetyEvent{"power_protection", detail.str()};
}

std::vector<uint8_t> A1Wire::command(const MotorCommand& c) const {
  const auto bytes = a1::encode(to_low_cmd(c, damping_kd_));
  return {bytes.begin(), bytes.end()};
}

const char* A1Wire::state(const uint8_t* data, size_t size, RobotState& out) const {
  a1::LowState s;
  const a1::WireError e = a1::decode(data, size, s);
  if (e != a1::WireError::kNone) return a1::wire_error_name(e);
  out = to_robot_state(s, foot_force_threshold_);
  return nullptr;
}

MotorCommand A1Wire::robot_command(const uint8_t* data, size_t size) const {
  a1::LowCmd low;
  return a1::decode(data, size, low) == a1::WireError::kNone ? from_low_cmd(low) : MotorCommand::damping();
}

std::vector<uint8_t> A1Wire::robot_state(const RobotState& s, double time_s) const {
  const auto bytes = a1::encode(to_low_state(s, time_s));
  return {bytes.begin(), bytes.end()};
}

nlohmann::json A1Wire::describe(const std::vector<uint8_t>& bytes) const {
  a1::LowCmd c;
  if (a1::decode(bytes.data(), bytes.size(), c) != a1::WireError::kNone) return nullptr;
  nlohmann::json legs = nlohmann::json::array();
  for (int j = 0; j < kLegs; ++j)
    legs.push_back({{"mode", c.motor[j].mode}, {"q", c.motor[j].q}, {"kp", c.motor[j].kp}, {"kd", c.motor[j].kd}});
  return {{"legs", legs}, {"hex", unitree::hex(bytes.data(), bytes.size())}};
}

void LowLevelLink::receive(const uint8_t* data, size_t size) {
  RobotState s;
  if (const char* why = wire_->state(data, size, s)) {
    ++rejected_;
    ++rejected_by_reason_[why];
    return;
  }
  ++accepted_;
  if (auto event = power_.check(s); event && !fault_) {
    fault_ = event;
    damp();
  }
  newest_ = s;
  newest_->tick = accepted_;  // the robot's clock has its own unit and wraps; the controller counts states
}

std::optional<RobotState> LowLevelLink::take_state() {
  auto s = newest_;
  newest_.reset();
  return s;
}

UdpA1Transport::UdpA1Transport(const std::string& host, int port, int local_port)
    : socket_("0.0.0.0", local_port),
      robot_(resolve(host, port)),
      address_("unitree-a1://" + host + ":" + std::to_string(port)) {}

void UdpA1Transport::send(const std::vector<uint8_t>& bytes) { socket_.send_to(robot_, bytes); }

long UdpA1Transport::receive(uint8_t* buffer, size_t capacity, double timeout_s) {
  for (const double until = monotonic_s() + timeout_s;;) {
    Endpoint from;
    const long n = socket_.receive(buffer, capacity, std::max(0.0, until - monotonic_s()), &from);
    if (n < 0 || from == robot_) return n;
    ++foreign_;  // a datagram from anyone else is not the robot's
  }
}

DryRunTransport::DryRunTransport(SimRobot& sim, double rate_hz, std::string address,
                                 std::shared_ptr<const LowLevelWire> wire)
    : sim_(sim),
      steps_per_command_(std::max(1, static_cast<int>(std::lround(1.0 / (rate_hz * sim.dt()))))),
      address_(std::move(address)),
      wire_(std::move(wire)) {}

void DryRunTransport::send(const std::vector<uint8_t>& bytes) {
  if (not_sent_++ == 0) first_ = bytes;
  last_ = bytes;
  const MotorCommand c = wire_->robot_command(bytes.data(), bytes.size());
  for (int k = 0; k < steps_per_command_; ++k) sim_.step(sim_.refuse(c).empty() ? c : MotorCommand::damping());
  reply_ = wire_->robot_state(sim_.state(), sim_.time());
}

long DryRunTransport::receive(uint8_t* buffer, size_t capacity, double) {
  if (!reply_) return -1;
  std::copy_n(reply_->begin(), std::min(capacity, reply_->size()), buffer);
  const long n = static_cast<long>(reply_->size());
  reply_.reset();
  return n;
}

nlohmann::json DryRunTransport::log() const {
  return {{"dry_run",
           {{"commands_not_sent", not_sent_},
            {"first_command", wire_->describe(first_)},
            {"last_command", wire_->describe(last_)}}}};
}

A1Robot::A1Robot(std::unique_ptr<A1Transport> transport, const A1Options& options)
    : LowLevelRobot(std::move(transport), A1Link(options),
                    {options.rate_hz, options.connect_timeout_s, "the A1",
                     "is the robot on, in low-level mode, and this computer on its network?"}) {}

LowLevelRobot::LowLevelRobot(std::unique_ptr<A1Transport> transport, LowLevelLink link, const LoopOptions& options)
    : transport_(std::move(transport)), options_(options), link_(std::move(link)) {
  late_us_.reserve(kTimingSamples);
  latency_us_.reserve(kTimingSamples);
  thread_ = std::thread([this] { loop(); });
  std::unique_lock<std::mutex> lock(mutex_);
  if (!first_state_.wait_for(lock, std::chrono::duration<double>(options.connect_timeout_s),
                             [this] { return link_.accepted() > 0; })) {
    lock.unlock();
    stop();
    throw InputError("no valid state from " + options.robot + " at " + transport_->describe() + " within " +
                     std::to_string(options.connect_timeout_s).substr(0, 3) + " s (" + options.hint + ")");
  }
}

LowLevelRobot::~LowLevelRobot() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    link_.damp();
    damped_exchanges_ = 0;
  }
  // Never leave the robot on its last target: a few exchanges of damping go out first.
  for (const double until = monotonic_s() + 0.5; monotonic_s() < until;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (damped_exchanges_ >= kFinalDampingExchanges) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  stop();
}

void LowLevelRobot::stop() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

void LowLevelRobot::loop() {
  use_realtime_scheduling(75);  // above the controller's 70: the robot's exchanges come first
  const double period = 1.0 / options_.rate_hz;
  double start = monotonic_s();
  uint8_t buffer[4096];  // more than the longest state (the Go2's 1180 bytes)
  for (long k = 0; !stopping_; ++k) {
    const double deadline = start + k * period;
    sleep_until(deadline);
    const double woke = monotonic_s();
    std::vector<uint8_t> bytes;
    bool damping;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      bytes = link_.next_command();
      damping = link_.damped();
    }
    transport_->send(bytes);
    const double sent = monotonic_s();
    // The robot answers each command with one state; wait for it until the next exchange.
    const long n = transport_->receive(buffer, sizeof(buffer), std::max(0.0, deadline + 0.9 * period - sent));
    const double answered = monotonic_s();
    std::lock_guard<std::mutex> lock(mutex_);
    ++exchanges_;
    damped_exchanges_ += damping;
    if (n >= 0) link_.receive(buffer, static_cast<size_t>(n));
    else ++missed_replies_;
    // A late answer must not queue up behind the next ones: every state waiting now is
    // judged (power protection counts each), and the newest is the one kept.
    for (long more; n >= 0 && (more = transport_->receive(buffer, sizeof(buffer), 0)) >= 0;)
      link_.receive(buffer, static_cast<size_t>(more));
    if (late_us_.size() < kTimingSamples) {
      late_us_.push_back(static_cast<float>((woke - deadline) * 1e6));
      if (n >= 0) latency_us_.push_back(static_cast<float>((answered - sent) * 1e6));
    }
    if (answered > deadline + period) {  // overran its slot: start the schedule afresh, no burst
      ++overruns_;
      start = answered - (k + 1) * period;
    }
    if (n >= 0) first_state_.notify_all();
  }
}

std::optional<RobotState> LowLevelRobot::poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  return link_.take_state();
}

void LowLevelRobot::send(const MotorCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  link_.set_target(command);
}

uint64_t LowLevelRobot::rejected_packets() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return link_.rejected();
}

std::optional<SafetyEvent> LowLevelRobot::fault() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return link_.fault();
}

nlohmann::json LowLevelRobot::log() const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json log = {{"address", transport_->describe()},
                        {"rate_hz", options_.rate_hz},
                        {"exchanges", exchanges_},
                        {"states_accepted", link_.accepted()},
                        {"states_rejected", link_.rejected()},
                        {"rejected_by_reason", link_.rejected_by_reason()},
                        {"missed_replies", missed_replies_},
                        {"overruns", overruns_},
                        {"send_jitter_us", spread(late_us_)},
                        {"reply_latency_us", spread(latency_us_)},
                        {"power_limit_w", link_.power_limit_w()},
                        {"peak_power_w", link_.peak_power_w()}};
  log.update(transport_->log());
  return log;
}

}  // namespace ftquad::deploy
