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
                            const std::vector<double>& weights, const Statistic& statistic, int replicates,
                            uint64_t seed) {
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

namespace {

double sample_variance(const std::vector<double>& v) {
  const double m = mean(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return ss / static_cast<double>(v.size() - 1);
}

void need_two(const std::vector<double>& v, const char* what) {
  if (v.size() < 2) throw InputError(std::string("an interval over seeds needs two seeds or more ") + what);
}

// P(0 < T < x) for Student's t with df degrees of freedom: Simpson's rule on the density.
double t_half_mass(double x, double df) {
  const double c = std::exp(std::lgamma((df + 1) / 2) - std::lgamma(df / 2)) / std::sqrt(df * M_PI);
  auto density = [&](double t) { return c * std::pow(1 + t * t / df, -(df + 1) / 2); };
  const int n = 4000;  // even
  const double h = x / n;
  double sum = density(0) + density(x);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4 : 2) * density(k * h);
  return sum * h / 3;
}

}  // namespace

double t_quantile_975(double df) {
  if (!(df > 0)) throw InputError("Student's t needs positive degrees of freedom");
  double lo = 0, hi = 1;
  while (t_half_mass(hi, df) < 0.475) hi *= 2;
  for (int k = 0; k < 60; ++k) {
    const double mid = (lo + hi) / 2;
    (t_half_mass(mid, df) < 0.475 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

Estimate seed_interval(const std::vector<double>& seeds) {
  need_two(seeds, "");
  const double m = mean(seeds), n = static_cast<double>(seeds.size());
  const double half = t_quantile_975(n - 1) * std::sqrt(sample_variance(seeds) / n);
  return {m, m - half, m + half};
}

Estimate welch_difference(const std::vector<double>& a, const std::vector<double>& b) {
  need_two(a, "on each side");
  need_two(b, "on each side");
  const double va = sample_variance(a) / static_cast<double>(a.size()),
               vb = sample_variance(b) / static_cast<double>(b.size());
  const double d = mean(a) - mean(b), se = std::sqrt(va + vb);
  if (se == 0) return {d, d, d};
  const double df = (va + vb) * (va + vb) /
                    (va * va / static_cast<double>(a.size() - 1) + vb * vb / static_cast<double>(b.size() - 1));
  const double half = t_quantile_975(df) * se;
  return {d, d - half, d + half};
}

}  // namespace ftquad::eval
