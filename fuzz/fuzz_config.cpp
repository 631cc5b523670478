// The config loader: YAML text (as a config file or a checkpoint's stored config holds it),
// then one `--set` assignment per further line, resolved into the env's spec. Bad input
// must end in InputError; anything else (another exception, a crash, a sanitizer report)
// is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "ftquad/common/config.h"
#include "ftquad/common/error.h"
#include "ftquad/env/env_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t split = input.find("\n---sets---\n");
  try {
    ftquad::Config cfg = ftquad::Config::parse(input.substr(0, split), "fuzz input");
    if (split != std::string::npos) {
      std::istringstream sets(input.substr(split + 12));
      for (std::string line; std::getline(sets, line);) cfg.set(line);
    }
    ftquad::EnvSpec::from_config(cfg);
    ftquad::Config::parse(cfg.dump(), "its dump");  // what a checkpoint stores reads back
  } catch (const ftquad::InputError&) {
  }
  return 0;
}
