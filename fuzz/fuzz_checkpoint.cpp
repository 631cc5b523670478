// Checkpoints and policy.pt files, as `ftquad eval --checkpoint` and `ftquad export` read
// them: bytes in, a policy whose networks its stored config builds, or an InputError out.
// They are LibTorch archives (zip, pickled tensors), read by LibTorch's own reader; the
// fuzzer sees coverage only in ftquad's code, since Debian's LibTorch is not instrumented.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "ftquad/common/error.h"
#include "ftquad/rl/checkpoint/checkpoint.h"

namespace {

// The loaders read a path: each input is written to this file, removed when the run ends.
struct InputFile {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("ftquad_fuzz_checkpoint_" + std::to_string(getpid()) + ".pt"))
          .string();
  ~InputFile() { std::filesystem::remove(path); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const InputFile file;
  const std::string& path = file.path;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const ftquad::rl::LoadedPolicy p = ftquad::rl::load_policy(path);
    if (!p.agent) std::abort();
  } catch (const ftquad::InputError&) {
  }
  try {
    ftquad::rl::stored_config(path);
  } catch (const ftquad::InputError&) {
  }
  return 0;
}
