// `ftquad infer --history`: JSON text in, a length x dim history of finite floats or an
// InputError out.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ftquad/common/error.h"
#include "ftquad/deploy/wire/history.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const auto& [length, dim] : {std::pair{2, 3}, std::pair{1, 42}}) {
    try {
      const auto h = ftquad::deploy::parse_history(text, "fuzz input", length, dim);
      if (h.size() != static_cast<size_t>(length * dim)) std::abort();
      for (const float v : h)
        if (!std::isfinite(v)) std::abort();
    } catch (const ftquad::InputError&) {
    }
  }
  return 0;
}
