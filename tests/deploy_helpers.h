#pragma once
// What the deploy stack's tests share (and the CLI's deploy tests): the shipped policy and
// its export, a free loopback port, an A1 state of a given power, and the simulated robot
// served on a thread.
#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/deploy/robots/sim_server.h"
#include "ftquad/deploy/wire/udp.h"
#include "ftquad/deploy/wire/unitree_a1.h"
#include "helpers.h"

namespace ftquad::test {

inline const std::string kShippedPolicy = "results/failure_jt_cnn/policy.pt";

inline std::string exported_shipped_policy(const ScratchDir& dir) {
  const std::string out = (dir.path / "policy.ts").string();
  deploy::export_policy(source_path(kShippedPolicy), out);
  return out;
}

// A command policy (configs/train/failure_jt_cnn_commands.yaml) whose actions are all zero,
// so that it holds the default pose whatever it is asked, exported.
inline std::string exported_standing_command_policy(const ScratchDir& dir) {
  const Config cfg = config_with({}, "configs/train/failure_jt_cnn_commands.yaml");
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  {
    torch::NoGradGuard no_grad;
    for (auto& p : agent->pi->parameters()) p.zero_();
  }
  const std::string pt = (dir.path / "standing_commands.pt").string(),
                    out = (dir.path / "standing_commands.ts").string();
  rl::save_policy(pt, agent, true, cfg.dump());
  deploy::export_policy(pt, out);
  return out;
}

// An A1 state whose every leg motor draws `watts_per_motor` (tau_est x dq).
inline deploy::a1::LowState with_power(double watts_per_motor) {
  deploy::a1::LowState s;
  for (int j = 0; j < kNumJoints; ++j) {
    s.motor[j].tau_est = 20;
    s.motor[j].dq = static_cast<float>(watts_per_motor / 20);
  }
  return s;
}

inline int free_port() { return deploy::UdpSocket("127.0.0.1", 0).port(); }

// A robot whose states the test sets; it records the commands.
class ScriptedRobot : public deploy::RobotInterface {
 public:
  std::optional<deploy::RobotState> next;
  std::vector<deploy::MotorCommand> commands;
  std::optional<deploy::RobotState> poll() override { return std::exchange(next, std::nullopt); }
  void send(const deploy::MotorCommand& c) override { commands.push_back(c); }
};

// A host that floods `port` on loopback from its own address until `on` is cleared:
// random bytes, truncated and corrupted copies of `valid` (a byte among the first
// `corruptible`, or any when 0), and with `replay` well-formed packets of a stale or a
// future sequence number; about 16k packets a second.
struct Flood {
  int port;
  std::vector<uint8_t> valid;
  size_t corruptible = 0;
  std::function<std::vector<uint8_t>(uint64_t)> replay;

  void run(const std::atomic<bool>& on, std::atomic<uint64_t>& count, unsigned seed) const {
    deploy::UdpSocket attacker("127.0.0.1", 0);
    const deploy::Endpoint target = deploy::resolve("127.0.0.1", port);
    const size_t span = corruptible ? corruptible : valid.size();
    std::mt19937 rng(seed);
    for (uint64_t k = 0; on; ++k) {
      std::vector<uint8_t> p;
      switch (k % (replay ? 4 : 3)) {
        case 0:
          p.resize(rng() % (2 * valid.size()));
          for (auto& b : p) b = static_cast<uint8_t>(rng());
          break;  // noise
        case 1:
          p.assign(valid.begin(), valid.begin() + static_cast<long>(rng() % valid.size()));
          break;  // truncated
        case 2:
          p = valid;
          p[rng() % span] ^= static_cast<uint8_t>(1 + rng() % 255);
          break;  // corrupted
        case 3:
          p = replay(rng() % 2 ? 1u : 1u << 30);
          break;  // replayed / future
      }
      attacker.send_to(target, p);
      ++count;
      if (k % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
};

// The simulated robot behind UDP, served on a thread for the test.
class ServedRobot {
 public:
  explicit ServedRobot(double seconds = 0, deploy::PacketAuth auth = {},
                       deploy::WireProtocol protocol = deploy::WireProtocol::kFtquad)
      : robot_(spec_with({}), {}) {
    deploy::SimServerOptions o;
    o.protocol = protocol;
    o.seconds = seconds;
    o.auth = std::move(auth);
    std::promise<int> port;
    auto ready = port.get_future();
    thread_ = std::thread([this, o, p = std::move(port)]() mutable {
      stats_ = deploy::serve(robot_, o, stop_, [&p](int bound) { p.set_value(bound); });
    });
    port_ = ready.get();
  }
  ~ServedRobot() { finish(); }
  deploy::SimServerStats finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return stats_;
  }
  int port() const { return port_; }
  std::string url() const { return "udp://127.0.0.1:" + std::to_string(port_); }

 private:
  deploy::SimRobot robot_;
  std::atomic<bool> stop_{false};
  deploy::SimServerStats stats_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace ftquad::test
