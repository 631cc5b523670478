#pragma once
// Summary statistics of the evaluation protocols, on plain numbers.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "ftquad/common/percentile.h"

namespace ftquad::eval {

using ftquad::percentile;

double mean(const std::vector<double>& v);  // 0 for an empty list
// Each value replaced by the mean of it and the window - 1 before it (fewer at the start).
std::vector<double> trailing_mean(const std::vector<double>& v, std::size_t window);
// Survival after a failure, percent of `window`: the clock starts at the failure and stops
// at the fall or at the end of the window; a fall before the failure counts 0.
// fall_time < 0: no fall.
double survival_percent(double failure_time, double fall_time, double window);

// A statistic over seeds with its 95 % confidence interval. values[s][i]: seed s,
// instance i; every seed met the same instances (paired seeds). The estimate is the mean
// over seeds of statistic(values[s]); the interval is the 2.5 and 97.5 percentiles of
// `replicates` bootstrap replicates, each drawing seeds with replacement and instances with
// replacement, the same instances for every seed drawn. Deterministic for a given seed.
struct Estimate {
  double mean = 0, lo = 0, hi = 0;
};
using Statistic = std::function<double(const std::vector<double>&)>;
Estimate paired_bootstrap(const std::vector<std::vector<double>>& values, const Statistic& statistic, int replicates,
                          uint64_t seed);

// The same for the difference of two agents met with the same instances (a[s][i] and b[s][i]
// instance i alike): mean over a's seeds minus mean over b's, each replicate drawing one set
// of instances for both and each agent's seeds with replacement.
Estimate paired_difference(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                           const Statistic& statistic, int replicates, uint64_t seed);

// The seed as the unit: each value one seed's figure. seed_interval is the mean with its
// 95 % Student t interval (n - 1 degrees of freedom); welch_difference the difference of
// two means with Welch's interval (Welch-Satterthwaite degrees of freedom). Both need two
// values a side, else InputError.
Estimate seed_interval(const std::vector<double>& seeds);
Estimate welch_difference(const std::vector<double>& a, const std::vector<double>& b);
// The 97.5 % quantile of Student's t with `df` > 0 degrees of freedom (not only whole ones).
double t_quantile_975(double df);

}  // namespace ftquad::eval
