// `--lock`, `--free-swing` and `--softlock` JOINT@TIME[:TOL] against the A1's joints: an
// event naming one of them at a finite time, or an InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ftquad/common/config.h"
#include "ftquad/common/error.h"
#include "ftquad/env/failure.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ftquad::RobotSpec robot = ftquad::RobotSpec::from_config(ftquad::Config());
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const auto kind :
       {ftquad::FailureKind::kLock, ftquad::FailureKind::kFreeSwing, ftquad::FailureKind::kSoftLock}) {
    try {
      const ftquad::FailureEvent e = ftquad::parse_failure_event("--lock", text, kind, robot);
      if (e.joint < 0 || e.joint >= ftquad::kNumJoints || !std::isfinite(e.time) || e.time < 0) std::abort();
    } catch (const ftquad::InputError&) {
    }
  }
  return 0;
}
