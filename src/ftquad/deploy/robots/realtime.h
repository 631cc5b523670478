#pragma once
// Monotonic time, and sleeping until an absolute deadline (no drift from relative sleeps).
#include <vector>

namespace ftquad::deploy {

double monotonic_s();
void sleep_until(double deadline_s);
// Asks for SCHED_FIFO at `priority` (1..99) for the calling thread, so a control loop does
// not wait behind batch work on a busy machine; false where the system refuses (no
// CAP_SYS_NICE), which only costs timing jitter.
bool use_realtime_scheduling(int priority);

}  // namespace ftquad::deploy
