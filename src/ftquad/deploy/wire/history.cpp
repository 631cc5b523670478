#include "ftquad/deploy/wire/history.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "ftquad/common/error.h"

namespace ftquad::deploy {

void ObservationHistory::reset(const float* obs) {
  for (int s = 0; s < length_; ++s) std::copy(obs, obs + dim_, data_.begin() + static_cast<long>(s) * dim_);
}

void ObservationHistory::push(const float* obs) {
  std::copy(data_.begin() + dim_, data_.end(), data_.begin());  // 8 kB a tick: cheaper than any bookkeeping
  std::copy(obs, obs + dim_, data_.end() - dim_);
}

std::vector<float> parse_history(const std::string& text, const std::string& origin, int length, int dim) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(origin + " is not valid JSON: " + e.what());
  }
  const std::string shape = "{\"history\": [[" + std::to_string(dim) + " numbers] x " + std::to_string(length) + "]}";
  if (!j.is_object() || !j.contains("history") || !j["history"].is_array() ||
      j["history"].size() != static_cast<size_t>(length))
    throw InputError(origin + " must hold " + shape);
  std::vector<float> out;
  for (const auto& step : j["history"]) {
    if (!step.is_array() || step.size() != static_cast<size_t>(dim)) throw InputError(origin + " must hold " + shape);
    for (const auto& v : step) {
      // A double beyond float's range would become infinite (and converting it is undefined).
      if (!v.is_number() || !(std::abs(v.get<double>()) <= std::numeric_limits<float>::max()))
        throw InputError(origin + ": every history value must be a finite number within float's range");
      out.push_back(v.get<float>());
    }
  }
  return out;
}

}  // namespace ftquad::deploy
