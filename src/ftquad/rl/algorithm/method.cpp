#include "ftquad/rl/algorithm/method.h"

#include "ftquad/common/error.h"

namespace ftquad::rl {
namespace {

struct Names {
  Method method;
  const char* name;
  const char* label;
};
constexpr Names kNames[] = {{Method::kTeacher, "teacher", "T"},
                            {Method::kJointTraining, "jt", "JT"},
                            {Method::kSeparateSupervised, "ss", "SS"}};

const Names& names_of(Method m) {
  for (const auto& n : kNames)
    if (n.method == m) return n;
  throw std::logic_error("method_name: a Method without a name");
}

}  // namespace

Method parse_method(const std::string& text) {
  for (const auto& n : kNames)
    if (text == n.name) return n.method;
  throw InputError("'train.method' must be teacher, jt or ss, got '" + text + "'");
}

Method method_of(const Config& cfg) { return parse_method(cfg.str("train.method")); }
const char* method_name(Method m) { return names_of(m).name; }
const char* method_label(Method m) { return names_of(m).label; }

}  // namespace ftquad::rl
