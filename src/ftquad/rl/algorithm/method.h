#pragma once
// The training methods the paper compares, one name each: [T] the teacher alone (mu + pi),
// [JT] the paper's joint training, [SS] RMA's separate supervised transfer. The config's text
// for them (train.method: teacher, jt, ss) is read and written here alone; the student
// adaptors' kinds (networks.adaptor.kind) are the networks' (modules/net_spec.h).
#include <string>

#include "ftquad/common/config.h"

namespace ftquad::rl {

enum class Method { kTeacher, kJointTraining, kSeparateSupervised };

Method parse_method(const std::string& text);                           // InputError naming train.method
Method method_of(const Config& cfg);                                    // cfg's train.method
const char* method_name(Method m);                                      // the config's text: teacher, jt, ss
const char* method_label(Method m);                                     // the paper's: T, JT, SS
inline bool trains_student(Method m) { return m != Method::kTeacher; }  // phi, deployed on z_hat

}  // namespace ftquad::rl
