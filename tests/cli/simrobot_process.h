#pragma once
// Child processes for the CLI's deploy tests: any program, and `ftquad simrobot`.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "helpers.h"

namespace ftquad::test {

// A child process (argv: the program first), its stdout in DIR/NAME.log; stopped (SIGTERM) at
// the end of the test.
class ChildProcess {
 public:
  ChildProcess(const ScratchDir& dir, const std::string& name, std::vector<std::string> args)
      : log_((dir.path / (name + ".log")).string()) {
    pid_ = fork();
    if (pid_ == 0) {
      if (!std::freopen(log_.c_str(), "w", stdout)) _exit(127);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  // Waits (up to 30 s) for its output to hold `word`.
  bool ready(const std::string& word = "ready") const {
    for (int k = 0; k < 600; ++k) {
      if (text().find(word) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  // Waits for its own end (at most `seconds`, then stops it); its last line as JSON.
  nlohmann::json wait(double seconds) {
    for (int k = 0; pid_ > 0 && k < seconds * 20; ++k) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) pid_ = -1;
      else std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return stop();
  }
  // Stops it and returns its last line (its summary, JSON).
  nlohmann::json stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    std::istringstream in(text());
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    return nlohmann::json::parse(last, nullptr, false);
  }
  std::string text() const {
    std::ifstream in(log_);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
};

// `ftquad simrobot --port PORT [ARGS...]` (of the A1, or of the robot a `--config` in ARGS
// names), ready once it is listening.
class SimRobotProcess : public ChildProcess {
 public:
  SimRobotProcess(const ScratchDir& dir, int port, std::vector<std::string> args = {})
      : ChildProcess(dir, "simrobot", with_command(port, std::move(args))) {}
  bool ready() const { return ChildProcess::ready("listening"); }

 private:
  static std::vector<std::string> with_command(int port, std::vector<std::string> args) {
    args.insert(args.begin(), {FTQUAD_BINARY, "simrobot", "--port", std::to_string(port)});
    return args;
  }
};

}  // namespace ftquad::test
