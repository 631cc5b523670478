#include "ftquad/common/percentile.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  if (!(p >= 0 && p <= 100)) throw InputError("percentile must be within 0..100");
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace ftquad
