#pragma once
// The p-th percentile (p in [0, 100]) with linear interpolation between order statistics
// (numpy's default): p = 0 is the minimum, 100 the maximum, 50 the median; 0 for no values.
// The one definition for evaluation statistics and latency figures alike.
#include <vector>

namespace ftquad {

double percentile(std::vector<double> v, double p);  // InputError unless 0 <= p <= 100

}  // namespace ftquad
