#include "ftquad/deploy/robots/realtime.h"

#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

namespace ftquad::deploy {

double monotonic_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void sleep_until(double deadline_s) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(std::floor(deadline_s));
  t.tv_nsec = static_cast<long>((deadline_s - std::floor(deadline_s)) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

bool use_realtime_scheduling(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return sched_setscheduler(0, SCHED_FIFO, &p) == 0;
}

}  // namespace ftquad::deploy
