#pragma once
// The training progress display: one line rewritten in place on a terminal, plain lines
// (one per iteration) when output goes to a file or pipe.
#include <string>

namespace ftquad::rl {

class Progress {
 public:
  // mode: auto (line on a terminal, else plain) | line | plain | off
  explicit Progress(const std::string& mode);
  void show(const std::string& text);
  void finish();  // ends a rewritten line

 private:
  bool line_ = false, off_ = false, shown_ = false;
};

// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

}  // namespace ftquad::rl
