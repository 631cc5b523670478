#include "ftquad/deploy/sim_server.h"

#include "ftquad/deploy/realtime.h"

namespace ftquad::deploy {
namespace {

class Server {
 public:
  Server(SimRobot& robot, const SimServerOptions& options) : robot_(robot), options_(options), socket_("127.0.0.1", options.port) {}
  int port() const { return socket_.port(); }

  // Reads every waiting datagram (waiting up to timeout_s for the first).
  void receive(double timeout_s) {
    uint8_t buffer[2 * kCommandSize + PacketAuth::kTagSize];
    Endpoint from;
    for (double wait = timeout_s;; wait = 0) {
      const long n = socket_.receive(buffer, sizeof(buffer), wait, &from);
      if (n < 0) return;
      if (have_client_ && from != client_) {
        reject("foreign sender");
        continue;
      }
      CommandPacket p;
      const PacketError e = decode(buffer, static_cast<size_t>(n), p, options_.auth);
      if (e != PacketError::kNone) {
        reject(packet_error_name(e));
        continue;
      }
      if (have_client_ && p.seq <= last_seq_) {
        reject("stale sequence number");
        continue;
      }
      const MotorCommand c = from_packet(p);
      const std::string why = robot_.refuse(c);
      if (!why.empty()) {
        reject(why);
        continue;
      }
      client_ = from;
      have_client_ = true;
      last_seq_ = p.seq;
      command_ = c;
      last_command_ = monotonic_s();
      ++stats_.accepted;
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
      RobotState s = robot_.state();
      s.mode = c.mode;
      s.command_seq = last_seq_;
      s.rejected_commands = static_cast<uint32_t>(stats_.rejected);
      socket_.send_to(client_, encode(to_packet(s, static_cast<uint32_t>(stats_.ticks)), options_.auth));
    }
    return stats_;
  }

 private:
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
