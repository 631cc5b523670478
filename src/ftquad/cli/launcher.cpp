#include "ftquad/cli/launcher.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <map>

#include "ftquad/common/error.h"
#include "ftquad/common/local_port.h"

namespace ftquad::cli {
namespace {

std::vector<std::string> g_args;
volatile sig_atomic_t g_signal = 0;
void remember_signal(int s) { g_signal = s; }

}  // namespace

namespace {

// The command line without --nproc N / --nproc=N.
std::vector<std::string> rank_arguments() {
  std::vector<std::string> out;
  for (size_t k = 0; k < g_args.size(); ++k) {
    if (g_args[k] == "--nproc") {
      ++k;
      continue;
    }
    if (g_args[k].rfind("--nproc=", 0) == 0) continue;
    out.push_back(g_args[k]);
  }
  return out;
}

pid_t start_rank(int rank, int nproc, int port, const std::vector<std::string>& args) {
  const pid_t launcher = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("--nproc: fork failed: ") + std::strerror(errno));
  if (pid > 0) return pid;
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // no rank outlives the launcher
  if (::getppid() != launcher) ::_exit(1);
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  const std::map<std::string, std::string> vars = {
      {"RANK", std::to_string(rank)},        {"LOCAL_RANK", std::to_string(rank)},
      {"WORLD_SIZE", std::to_string(nproc)}, {"LOCAL_WORLD_SIZE", std::to_string(nproc)},
      {"MASTER_ADDR", "127.0.0.1"},          {"MASTER_PORT", std::to_string(port)}};
  for (const auto& [k, v] : vars) ::setenv(k.c_str(), v.c_str(), 1);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv("/proc/self/exe", argv.data());
  ::_exit(127);
}

std::string describe(int status) {
  if (WIFSIGNALED(status))
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "exited with code " + std::to_string(WEXITSTATUS(status));
}

int exit_code(int status) { return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status); }

}  // namespace

void set_command_line(int argc, char** argv) { g_args.assign(argv, argv + argc); }

int run_ranks(int nproc) {
  if (nproc < 1) throw InputError("--nproc must be at least 1");
  const int port = free_local_port();
  const std::vector<std::string> args = rank_arguments();
  struct sigaction sa {};
  sa.sa_handler = remember_signal;  // no SA_RESTART: waitpid returns to pass the signal on
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGALRM, &sa, nullptr);
  std::map<pid_t, int> running;  // pid -> rank
  std::map<int, int> ended;      // rank -> wait status
  for (int r = 0; r < nproc; ++r) running[start_rank(r, nproc, port, args)] = r;
  // A rank that ends with kExitPeerLost only saw another rank go: the cause is a rank
  // that failed otherwise, or one that had to be killed after the grace period (it hung).
  int cause_rank = -1, cause_status = 0, hung_rank = -1;
  bool ending = false, stopped = false;
  auto signal_all = [&](int signal) {
    for (const auto& [pid, rank] : running) ::kill(pid, signal);
  };
  while (!running.empty()) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno != EINTR) break;
      const int s = g_signal;
      g_signal = 0;
      if (s == SIGALRM) {  // the grace period is over
        if (!running.empty()) hung_rank = running.begin()->second;
        signal_all(SIGKILL);
      } else if (s != 0) {
        signal_all(s);
      }
      continue;
    }
    const int rank = running[pid];
    running.erase(pid);
    ended[rank] = status;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 130) stopped = true;
    if (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 130)) continue;
    const bool consequence =
        (WIFEXITED(status) && WEXITSTATUS(status) == kExitPeerLost) || (ending && WIFSIGNALED(status));
    if (cause_rank < 0 || (exit_code(cause_status) == kExitPeerLost && !consequence)) {
      cause_rank = rank;
      cause_status = status;
    }
    if (!ending) {
      ending = true;
      signal_all(SIGTERM);
      ::alarm(10);
    }
  }
  ::alarm(0);
  if (cause_rank < 0) return stopped ? 130 : 0;
  if (hung_rank >= 0 && exit_code(cause_status) == kExitPeerLost) {
    std::cerr << "ftquad: rank " << hung_rank << " of " << nproc << " hung: rank " << cause_rank
              << " lost it, and it did not end within 10 s of SIGTERM, so the launcher killed it\n";
  } else {
    std::cerr << "ftquad: rank " << cause_rank << " of " << nproc << " " << describe(cause_status)
              << "; the launcher ended the other ranks:";
    for (const auto& [rank, status] : ended)
      if (rank != cause_rank) std::cerr << " rank " << rank << " " << describe(status) << ";";
    std::cerr << "\n";
  }
  return exit_code(cause_status);
}

}  // namespace ftquad::cli
