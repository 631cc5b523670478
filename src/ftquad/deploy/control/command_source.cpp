#include "ftquad/deploy/control/command_source.h"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <numeric>
#include <sstream>

#include "ftquad/common/error.h"

namespace ftquad::deploy {
namespace {

bool within(double v, const std::pair<double, double>& r) { return v >= r.first && v <= r.second; }

std::string range_text(const std::pair<double, double>& r) {
  std::ostringstream s;
  s << "[" << r.first << ", " << r.second << "]";
  return s.str();
}

}  // namespace

void check_command_ranges(const CommandSpec& trained, const CommandSpec& wanted) {
  const std::pair<const char*, std::pair<double, double> CommandSpec::*> ranges[] = {
      {"--vx-range", &CommandSpec::vx}, {"--vy-range", &CommandSpec::vy}, {"--yaw-rate-range", &CommandSpec::yaw_rate}};
  for (const auto& [option, member] : ranges) {
    const auto& w = wanted.*member;
    const auto& t = trained.*member;
    if (!(w.first <= w.second))
      throw InputError(std::string(option) + " " + range_text(w) + ": MIN must not exceed MAX");
    if (!(w.first >= t.first && w.second <= t.second))
      throw InputError(std::string(option) + " " + range_text(w) + " reaches beyond the policy's trained range " +
                       range_text(t));
  }
}

// --- the terminal's keys -------------------------------------------------------------------

TerminalKeys::TerminalKeys(const CommandSpec& ranges, int fd) : ranges_(ranges), fd_(fd) {
  if (isatty(fd_) && tcgetattr(fd_, &saved_) == 0) {
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);  // ISIG stays: Ctrl-C still stops the run
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    restore_ = tcsetattr(fd_, TCSANOW, &raw) == 0;
  }
}

TerminalKeys::~TerminalKeys() {
  if (restore_) tcsetattr(fd_, TCSANOW, &saved_);
}

std::optional<Command> TerminalKeys::poll(double, const RobotState*) {
  while (!ended_) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0 || !(p.revents & (POLLIN | POLLHUP | POLLERR))) break;
    uint8_t bytes[64];
    const ssize_t n = read(fd_, bytes, sizeof(bytes));
    if (n <= 0) {
      ended_ = n == 0 || (errno != EAGAIN && errno != EINTR);
      break;
    }
    for (ssize_t k = 0; k < n; ++k) take(bytes[k]);
  }
  if (ended_) return std::nullopt;
  return command_;
}

// One byte: a letter or space, or part of an arrow key's ESC [ A..D.
void TerminalKeys::take(uint8_t byte) {
  std::optional<Steer> steer_by;
  if (escape_ == 1) {
    escape_ = byte == '[' ? 2 : 0;
    return;
  }
  if (escape_ == 2) {
    escape_ = 0;
    if (byte == 'A') steer_by = Steer::kFaster;
    if (byte == 'B') steer_by = Steer::kSlower;
    if (byte == 'C') steer_by = Steer::kRight;
    if (byte == 'D') steer_by = Steer::kLeft;
  } else {
    switch (byte) {
      case 0x1b:
        escape_ = 1;
        return;
      case 'w':
      case 'W':
        steer_by = Steer::kFaster;
        break;
      case 's':
      case 'S':
        steer_by = Steer::kSlower;
        break;
      case 'a':
      case 'A':
        steer_by = Steer::kLeft;
        break;
      case 'd':
      case 'D':
        steer_by = Steer::kRight;
        break;
      case 'q':
      case 'Q':
        steer_by = Steer::kTurnLeft;
        break;
      case 'e':
      case 'E':
        steer_by = Steer::kTurnRight;
        break;
      case ' ':
        steer_by = Steer::kStop;
        break;
      default:
        break;
    }
  }
  if (!steer_by) return;
  command_ = steer(ranges_, command_, *steer_by);
  ++keys_;
}

// --- UDP command packets -------------------------------------------------------------------

UdpCommands::UdpCommands(const CommandSpec& ranges, const std::string& host, int port, double timeout_s,
                         PacketAuth auth)
    : ranges_(ranges), socket_(host, port), timeout_s_(timeout_s), auth_(std::move(auth)) {
  if (!(timeout_s > 0)) throw InputError("--command-timeout must be positive");
}

std::string UdpCommands::refuse(const VelocityPacket& p, const Endpoint& from, bool stale) const {
  if (!stale && have_client_ && from != client_) return "foreign sender";
  if (!stale && accepted_ > 0 && p.seq <= last_seq_) return "old seq";
  if (!within(p.vx, ranges_.vx) || !within(p.vy, ranges_.vy) || !within(p.yaw_rate, ranges_.yaw_rate))
    return "out of range";
  return "";
}

std::optional<Command> UdpCommands::poll(double t, const RobotState*) {
  uint8_t buffer[256];  // more than any packet, so a longer datagram is a wrong size, never read past
  Endpoint from;
  for (long n; (n = socket_.receive(buffer, sizeof(buffer), 0, &from)) >= 0;) {
    VelocityPacket p;
    const PacketError e = decode(buffer, static_cast<size_t>(n), p, auth_);
    const bool stale = accepted_ == 0 || t - last_t_ > timeout_s_;
    const std::string why = e != PacketError::kNone ? packet_error_name(e) : refuse(p, from, stale);
    if (!why.empty()) {
      ++rejected_[why];
      continue;
    }
    client_ = from;
    have_client_ = true;
    last_seq_ = p.seq;
    last_t_ = t;
    ++accepted_;
    command_ = p.mode == static_cast<uint8_t>(VelocityMode::kStop) ? Command{0, 0, 0} : Command{p.vx, p.vy, p.yaw_rate};
  }
  if (accepted_ == 0 || t - last_t_ > timeout_s_) return std::nullopt;
  return command_;
}

long UdpCommands::rejected() const {
  return std::accumulate(rejected_.begin(), rejected_.end(), 0L, [](long s, const auto& r) { return s + r.second; });
}

nlohmann::json UdpCommands::log() const {
  return {{"port", port()},
          {"accepted_packets", accepted_},
          {"rejected_packets", rejected()},
          {"rejected_by_reason", rejected_}};
}

// --- the A1's remote -----------------------------------------------------------------------

std::optional<Command> RemoteSticks::poll(double t, const RobotState* fresh) {
  if (fresh && fresh->remote) {
    const a1::Remote& r = *fresh->remote;
    command_ = stick_command(ranges_, r.ly, -r.lx, -r.rx);
    last_t_ = t;
  }
  if (t - last_t_ > timeout_s_) return std::nullopt;
  return command_;
}

}  // namespace ftquad::deploy
