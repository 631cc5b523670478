// `ftquad report`'s reading of protocol results: the input, split at NUL bytes, is up to
// four result files (so that tables that pair results, such as Table I, are reached), then
// the report is made from them. Damaged results end in an InputError (the CLI's exit 2);
// any other exception escapes, and libFuzzer reports it as a finding.
#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "ftquad/common/error.h"
#include "ftquad/eval/report.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    char name[] = "/tmp/ftquad_fuzz_report.XXXXXX";
    return std::string(mkdtemp(name));
  }();
  std::vector<std::string> paths;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (size_t begin = 0; begin <= text.size() && paths.size() < 4;) {
    const size_t end = std::min(text.find('\0', begin), text.size());
    paths.push_back(dir + "/r" + std::to_string(paths.size()) + ".json");
    std::ofstream(paths.back(), std::ios::binary | std::ios::trunc) << text.substr(begin, end - begin);
    begin = end + 1;
  }
  try {
    const auto report = ftquad::eval::make_report(ftquad::eval::read_report_inputs(paths), "fuzz", "");
    if (report.html.empty() || report.markdown.empty()) std::abort();
  } catch (const ftquad::InputError&) {
  }
  return 0;
}
