#pragma once
// `ftquad simrobot` as a child process, for the CLI's deploy tests.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "helpers.h"

namespace ftquad::test {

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

}  // namespace ftquad::test
