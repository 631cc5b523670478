#include "ftquad/rl/runner/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "ftquad/common/error.h"

namespace ftquad::rl {

Progress::Progress(const std::string& mode) {
  if (mode == "auto") line_ = isatty(fileno(stdout));
  else if (mode == "line") line_ = true;
  else if (mode == "off") off_ = true;
  else if (mode != "plain") throw InputError("'train.progress' must be auto, line, plain or off, got '" + mode + "'");
}

void Progress::show(const std::string& text) {
  if (off_) return;
  if (line_) std::printf("\r\033[K%s", text.c_str());
  else std::printf("%s\n", text.c_str());
  std::fflush(stdout);
  shown_ = true;
}

void Progress::finish() {
  if (line_ && shown_) std::printf("\n");
  shown_ = false;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, s / 60 % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

}  // namespace ftquad::rl
