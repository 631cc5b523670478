#include "ftquad/eval/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "ftquad/common/error.h"
#include "ftquad/common/rng.h"

namespace ftquad::eval {

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::vector<double> trailing_mean(const std::vector<double>& v, size_t window) {
  if (window < 1) throw InputError("a trailing mean needs a window of at least 1");
  std::vector<double> out;
  double sum = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    sum += v[k] - (k >= window ? v[k - window] : 0.0);
    out.push_back(sum / static_cast<double>(std::min(k + 1, window)));
  }
  return out;
}

double survival_percent(double failure_time, double fall_time, double window) {
  if (fall_time < 0) return 100.0;
  return 100.0 * std::clamp(fall_time - failure_time, 0.0, window) / window;
}

namespace {

// sum over groups g of weight[g] * (mean over g's seeds of statistic), with its interval;
// every group met the same instances.
Estimate weighted_bootstrap(const std::vector<const std::vector<std::vector<double>>*>& groups,
                            const std::vector<double>& weights, const Statistic& statistic, int replicates, uint64_t seed) {
  const size_t n = groups.front()->empty() ? 0 : groups.front()->front().size();
  for (const auto* g : groups) {
    if (g->empty() || n == 0) throw InputError("a bootstrap needs at least one seed and one instance");
    for (const auto& v : *g)
      if (v.size() != n) throw InputError("paired seeds must have the same instances");
  }
  Estimate e;
  for (size_t g = 0; g < groups.size(); ++g)
    for (const auto& v : *groups[g]) e.mean += weights[g] * statistic(v) / static_cast<double>(groups[g]->size());
  Rng rng(seed);
  std::vector<double> replicate_means, drawn(n);
  std::vector<size_t> instances(n);
  for (int b = 0; b < replicates; ++b) {
    for (auto& i : instances) i = static_cast<size_t>(rng.integer(0, static_cast<int>(n) - 1));
    double total = 0;
    for (size_t g = 0; g < groups.size(); ++g) {
      const int seeds = static_cast<int>(groups[g]->size());
      double sum = 0;
      for (int s = 0; s < seeds; ++s) {
        const auto& v = (*groups[g])[static_cast<size_t>(rng.integer(0, seeds - 1))];
        for (size_t k = 0; k < n; ++k) drawn[k] = v[instances[k]];
        sum += statistic(drawn);
      }
      total += weights[g] * sum / seeds;
    }
    replicate_means.push_back(total);
  }
  e.lo = percentile(replicate_means, 2.5);
  e.hi = percentile(replicate_means, 97.5);
  return e;
}

}  // namespace

Estimate paired_bootstrap(const std::vector<std::vector<double>>& values, const Statistic& statistic, int replicates,
                          uint64_t seed) {
  return weighted_bootstrap({&values}, {1.0}, statistic, replicates, seed);
}

Estimate paired_difference(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                           const Statistic& statistic, int replicates, uint64_t seed) {
  return weighted_bootstrap({&a, &b}, {1.0, -1.0}, statistic, replicates, seed);
}

}  // namespace ftquad::eval
