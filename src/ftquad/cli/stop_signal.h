#pragma once
// SIGINT and SIGTERM set a flag (for a clean stop) while a StopOnSignal lives.
#include <atomic>
#include <csignal>

namespace ftquad::cli {

class StopOnSignal {
 public:
  StopOnSignal() {
    flag() = false;
    std::signal(SIGINT, raise_flag);
    std::signal(SIGTERM, raise_flag);
  }
  ~StopOnSignal() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  static std::atomic<bool>& flag() {
    static std::atomic<bool> stop{false};
    return stop;
  }

 private:
  static void raise_flag(int) { flag() = true; }
};

}  // namespace ftquad::cli
