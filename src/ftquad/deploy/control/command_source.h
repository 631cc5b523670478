#pragma once
// Where a deployed command policy's velocity command (vx, vy, yaw rate) comes from: the
// terminal's keys, UDP command packets (wire/ftquad_protocol.h's VelocityPacket), the A1's handheld
// remote or (cli/deploy.cpp, through GLFW) a gamepad. Every tick the controller polls its one
// source; a source with nothing to give is stale, the controller then asks for a zero
// command (stand still) and its safety supervisor reports it (controller.h).
#include <termios.h>

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ftquad/deploy/robots/robot_interface.h"
#include "ftquad/deploy/wire/ftquad_protocol.h"
#include "ftquad/deploy/wire/packet_auth.h"
#include "ftquad/deploy/wire/udp.h"
#include "ftquad/env/steering.h"

namespace ftquad::deploy {

class CommandSource {
 public:
  virtual ~CommandSource() = default;
  // The command at controller time t (s), given the state that arrived this tick (null when
  // none did): none while the source is stale.
  virtual std::optional<Command> poll(double t, const RobotState* fresh) = 0;
  virtual std::string name() const = 0;                                    // in the log and the supervisor's reports
  virtual nlohmann::json log() const { return nlohmann::json::object(); }  // the source's own counters
};

// Checks `--vx-range`-style narrowing: each of `wanted`'s ranges has min <= max and lies
// within the policy's trained range; InputError naming the option otherwise.
void check_command_ranges(const CommandSpec& trained, const CommandSpec& wanted);

// The terminal's keys (stdin by default): W/S or Up/Down vx, A/D or Left/Right vy, Q/E the
// yaw rate, Space stop, with play's steps, clamped to `ranges`. On a terminal it turns off
// line buffering and echo (Ctrl-C still signals) and restores them when destroyed; stale
// once its input ends (the terminal went away, a pipe closed).
class TerminalKeys : public CommandSource {
 public:
  explicit TerminalKeys(const CommandSpec& ranges, int fd = 0);
  ~TerminalKeys() override;
  TerminalKeys(const TerminalKeys&) = delete;
  TerminalKeys& operator=(const TerminalKeys&) = delete;
  std::optional<Command> poll(double t, const RobotState* fresh) override;
  std::string name() const override { return "keyboard"; }
  nlohmann::json log() const override { return {{"keys", keys_}}; }

 private:
  void take(uint8_t byte);
  CommandSpec ranges_;
  int fd_;
  bool restore_ = false, ended_ = false;
  termios saved_{};  // the terminal's settings before
  int escape_ = 0;   // bytes of an arrow key's escape sequence seen so far
  Command command_{};
  long keys_ = 0;
};

// UDP command packets on HOST:PORT. A packet counts when it is well formed (size, tag with a
// key, magic, version, checksum, finite values, a known mode), its seq is above the last
// accepted one, its values lie within `ranges`, and it comes from the current client; each
// other is refused and counted by reason. The client is the sender of the first accepted
// packet; once the source is stale, the next valid packet from any address takes over
// (and may start its seq anew). Stale `timeout_s` after the last accepted packet.
class UdpCommands : public CommandSource {
 public:
  UdpCommands(const CommandSpec& ranges, const std::string& host, int port, double timeout_s, PacketAuth auth = {});
  std::optional<Command> poll(double t, const RobotState* fresh) override;
  std::string name() const override { return "udp:" + std::to_string(socket_.port()); }
  nlohmann::json log() const override;
  int port() const { return socket_.port(); }
  long accepted() const { return accepted_; }
  long rejected() const;

 private:
  std::string refuse(const VelocityPacket& p, const Endpoint& from, bool stale) const;
  CommandSpec ranges_;
  UdpSocket socket_;
  double timeout_s_;
  PacketAuth auth_;
  Endpoint client_;
  bool have_client_ = false;
  uint32_t last_seq_ = 0;
  double last_t_ = 0;
  Command command_{};
  long accepted_ = 0;
  std::map<std::string, long> rejected_;
};

// The A1's handheld remote, from each state's wirelessRemote: left stick ly forward, lx
// sideways, right stick rx the yaw rate (pushed right: negative vy and yaw rate), scaled to
// `ranges` with a dead zone. Stale `timeout_s` after the last fresh state that carried the
// remote (the supervisor's stale-state check trips the controller sooner).
class RemoteSticks : public CommandSource {
 public:
  RemoteSticks(const CommandSpec& ranges, double timeout_s) : ranges_(ranges), timeout_s_(timeout_s) {}
  std::optional<Command> poll(double t, const RobotState* fresh) override;
  std::string name() const override { return "remote"; }

 private:
  CommandSpec ranges_;
  double timeout_s_;
  Command command_{};
  double last_t_ = -1e9;
};

}  // namespace ftquad::deploy
