#pragma once
// What the deploy stack's tests share: the shipped policy and its export, a free loopback
// port, the simulated robot served on a thread, and `ftquad simrobot` as a child process.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "ftquad/deploy/policy_export.h"
#include "ftquad/deploy/sim_server.h"
#include "ftquad/deploy/udp.h"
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

// `ftquad simrobot --port PORT [ARGS...]` as a child process (of the A1, or of the robot a
// `--config` in ARGS names), stopped (SIGTERM) at the end of the test.
class SimRobotProcess {
 public:
  SimRobotProcess(const ScratchDir& dir, int port, std::vector<std::string> args = {})
      : log_((dir.path / "simrobot.log").string()) {
    args.insert(args.begin(), {FTQUAD_BINARY, "simrobot", "--port", std::to_string(port)});
    pid_ = fork();
    if (pid_ == 0) {
      if (!std::freopen(log_.c_str(), "w", stdout)) _exit(127);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(FTQUAD_BINARY, argv.data());
      _exit(127);
    }
  }
  ~SimRobotProcess() { stop(); }
  // Waits (up to 20 s) for the "listening" line.
  bool ready() const {
    for (int k = 0; k < 400; ++k) {
      std::ifstream in(log_);
      if (std::string(std::istreambuf_iterator<char>(in), {}).find("listening") != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  // Stops it and returns its summary line (JSON).
  nlohmann::json stop() {
    if (pid_ <= 0) return {};
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    std::ifstream in(log_);
    std::string line, last;
    while (std::getline(in, line)) last = line;
    return nlohmann::json::parse(last, nullptr, false);
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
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
