#pragma once
// The controller's last H observations, oldest first, with the env's semantics: the first
// observation of a run fills every slot (as an episode start does in VecEnv).
#include <cstddef>
#include <string>
#include <vector>

namespace ftquad::deploy {

class ObservationHistory {
 public:
  ObservationHistory(int length, int dim) : length_(length), dim_(dim), data_(static_cast<size_t>(length) * dim) {}
  void reset(const float* obs);
  void push(const float* obs);
  const float* data() const { return data_.data(); }  // length x dim

 private:
  int length_, dim_;
  std::vector<float> data_;
};

// A history given as JSON text, {"history": [[dim numbers] x length]}, oldest first, as
// `ftquad infer` reads it; InputError naming `origin` for anything else, a value that is not
// a finite float included.
std::vector<float> parse_history(const std::string& text, const std::string& origin, int length, int dim);

}  // namespace ftquad::deploy
