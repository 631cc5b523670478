#include "ftquad/deploy/history.h"

#include <algorithm>

namespace ftquad::deploy {

void ObservationHistory::reset(const float* obs) {
  for (int s = 0; s < length_; ++s) std::copy(obs, obs + dim_, data_.begin() + static_cast<long>(s) * dim_);
}

void ObservationHistory::push(const float* obs) {
  std::copy(data_.begin() + dim_, data_.end(), data_.begin());  // 8 kB a tick: cheaper than any bookkeeping
  std::copy(obs, obs + dim_, data_.end() - dim_);
}

}  // namespace ftquad::deploy
