#include "ftquad/deploy/robots/sim_server.h"

#include "ftquad/common/error.h"
#include "ftquad/deploy/robots/a1_robot.h"
#include "ftquad/deploy/robots/realtime.h"

namespace ftquad::deploy {

WireProtocol parse_wire_protocol(const std::string& name) {
  if (name == "ftquad") return WireProtocol::kFtquad;
  if (name == "unitree-a1") return WireProtocol::kUnitreeA1;
  throw InputError("--protocol must be ftquad or unitree-a1, got '" + name + "'");
}

namespace {

class Server {
 public:
  Server(SimRobot& robot, const SimServerOptions& options)
      : robot_(robot), options_(options), socket_("127.0.0.1", options.port) {}
  int port() const { return socket_.port(); }

  // Reads every waiting datagram (waiting up to timeout_s for the first).
  void receive(double timeout_s) {
    uint8_t buffer[2 * a1::kCommandSize];  // the longer of the two protocols' commands, and more
    Endpoint from;
    for (double wait = timeout_s;; wait = 0) {
      const long n = socket_.receive(buffer, sizeof(buffer), wait, &from);
      if (n < 0) return;
      if (have_client_ && from != client_) {
        reject("foreign sender");
        continue;
      }
      MotorCommand c;
      uint32_t seq = 0;
      std::string why = decode_command(buffer, static_cast<size_t>(n), c, seq);
      if (why.empty()) why = robot_.refuse(c);
      if (!why.empty()) {
        reject(why);
        continue;
      }
      client_ = from;
      have_client_ = true;
      last_seq_ = seq;
      command_ = c;
      last_command_ = monotonic_s();
      ++stats_.accepted;
      if (a1()) send_state(command_);  // the A1 answers each command with one state
    }
  }

  SimServerStats run(const std::atomic<bool>& stop) {
    while (!stop && stats_.accepted == 0) receive(0.05);
    const double dt = robot_.dt();
    const double start = monotonic_s();
    bool limp = false;
    while (!stop && (options_.seconds <= 0 || robot_.time() < options_.seconds)) {
      sleep_until(start + stats_.ticks * dt);
      receive(0);
      const bool lost = monotonic_s() - last_command_ > options_.command_timeout_s;
      if (lost && !limp) ++stats_.limp_events;
      limp = lost;
      const MotorCommand& c = limp ? damping_ : command_;
      robot_.step(c);
      ++stats_.ticks;
      if (!a1()) send_state(c);  // ftquad's robot streams a state per physics step
    }
    return stats_;
  }

 private:
  bool a1() const { return options_.protocol == WireProtocol::kUnitreeA1; }

  // Why the datagram is refused (empty: `c` and `seq` hold the command).
  std::string decode_command(const uint8_t* data, size_t size, MotorCommand& c, uint32_t& seq) const {
    if (a1()) {
      a1::LowCmd low;
      const a1::WireError e = a1::decode(data, size, low);
      if (e != a1::WireError::kNone) return a1::wire_error_name(e);
      c = from_low_cmd(low);
      return "";
    }
    CommandPacket p;
    const PacketError e = decode(data, size, p, options_.auth);
    if (e != PacketError::kNone) return packet_error_name(e);
    if (have_client_ && p.seq <= last_seq_) return "stale sequence number";
    c = from_packet(p);
    seq = p.seq;
    return "";
  }

  void send_state(const MotorCommand& c) {
    RobotState s = robot_.state();
    if (a1()) {
      const auto bytes = a1::encode(to_low_state(s, robot_.time()));
      socket_.send_to(client_, std::vector<uint8_t>(bytes.begin(), bytes.end()));
      return;
    }
    s.mode = c.mode;
    s.command_seq = last_seq_;
    s.rejected_commands = static_cast<uint32_t>(stats_.rejected);
    socket_.send_to(client_, encode(to_packet(s, static_cast<uint32_t>(stats_.ticks)), options_.auth));
  }

  void reject(const std::string& reason) {
    ++stats_.rejected;
    ++stats_.rejected_by_reason[reason];
  }

  SimRobot& robot_;
  SimServerOptions options_;
  UdpSocket socket_;
  Endpoint client_;
  bool have_client_ = false;
  uint32_t last_seq_ = 0;
  MotorCommand command_ = MotorCommand::damping(), damping_ = MotorCommand::damping();
  double last_command_ = 0;
  SimServerStats stats_;
};

}  // namespace

SimServerStats serve(SimRobot& robot, const SimServerOptions& options, const std::atomic<bool>& stop,
                     const std::function<void(int port)>& ready) {
  Server server(robot, options);
  if (ready) ready(server.port());
  return server.run(stop);
}

}  // namespace ftquad::deploy
