#include <csignal>

#include "ftquad/cli/commands.h"

namespace ftquad::cli {

namespace {
std::atomic<bool> g_stop{false};
void request_stop(int) { g_stop = true; }
}  // namespace

StopOnSignal::StopOnSignal() {
  g_stop = false;
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

StopOnSignal::~StopOnSignal() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>& StopOnSignal::flag() const { return g_stop; }

}  // namespace ftquad::cli
