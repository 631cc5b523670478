#pragma once
// Monotonic time, sleeping until an absolute deadline (no drift from relative sleeps), and
// latency percentiles.
#include <vector>

namespace ftquad::deploy {

double monotonic_s();
void sleep_until(double deadline_s);
// The p-quantile (0..1, nearest rank) of `values`; 0 when empty.
double percentile(std::vector<double> values, double p);

}  // namespace ftquad::deploy
