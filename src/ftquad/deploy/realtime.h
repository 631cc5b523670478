#pragma once
// Monotonic time, sleeping until an absolute deadline (no drift from relative sleeps), and
// latency percentiles.
#include <vector>

namespace ftquad::deploy {

double monotonic_s();
void sleep_until(double deadline_s);
// Asks for SCHED_FIFO at `priority` (1..99) for the calling thread, so a control loop does
// not wait behind batch work on a busy machine; false where the system refuses (no
// CAP_SYS_NICE), which only costs timing jitter.
bool use_realtime_scheduling(int priority);
// The p-quantile (0..1, nearest rank) of `values`; 0 when empty.
double percentile(std::vector<double> values, double p);

}  // namespace ftquad::deploy
