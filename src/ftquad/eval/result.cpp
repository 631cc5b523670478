#include "ftquad/eval/result.h"

#include <cstdio>
#include <cstdlib>
#include <type_traits>

#include "ftquad/common/error.h"
#include "ftquad/rl/algorithm/method.h"

namespace ftquad::eval {

using nlohmann::json;

namespace {

std::string millions(int64_t frames) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%gM", frames / 1e6);
  return buf;
}

// Version 1's "%gM" (or "0"), as frames.
int64_t parse_millions(const std::string& text, const std::string& whole) {
  if (text == "0") return 0;
  char* end = nullptr;
  const double m = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || std::string(end) != "M" || !(m >= 0))
    throw InputError("agent.frames '" + whole + "' is not a budget such as 4M or 2M+2M");
  return static_cast<int64_t>(m * 1e6 + 0.5);
}

template <typename T>
void read(const json& j, const char* key, T& out) {
  if (!j.contains(key)) return;
  // A float where a count or seed belongs (1e40 would not fit: converting it is undefined).
  if constexpr (std::is_integral_v<T>)
    if (!j.at(key).is_number_integer())
      throw InputError(std::string("result field '") + key + "' is not a whole number");
  try {
    out = j.at(key).get<T>();
  } catch (const json::exception&) {
    throw InputError(std::string("result field '") + key + "' has the wrong type");
  }
}

}  // namespace

std::string AgentInfo::budget_text() const {
  if (method == "standing") return "0";
  return method == rl::method_name(rl::Method::kSeparateSupervised) ? millions(frames) + "+" + millions(phase2_frames)
                                                                    : millions(frames);
}

json AgentInfo::to_json() const {
  return {{"checkpoint", checkpoint},
          {"policy", policy},
          {"method", method},
          {"adaptor", adaptor},
          {"trained_env", trained_env},
          {"trained_terrains", trained_terrains},
          {"train_seed", train_seed},
          {"jt_ramp", jt_ramp},
          {"frames", frames},
          {"phase2_frames", phase2_frames},
          {"trained_frames", trained_frames},
          {"jt_return_share", jt_return_share},
          {"trained_mujoco", trained_mujoco}};
}

AgentInfo AgentInfo::from_json(const json& j, int version) {
  if (!j.is_object()) throw InputError("result field 'agent' is not an object");
  AgentInfo a;
  read(j, "checkpoint", a.checkpoint);
  read(j, "policy", a.policy);
  read(j, "method", a.method);
  read(j, "adaptor", a.adaptor);
  read(j, "trained_env", a.trained_env);
  read(j, "trained_terrains", a.trained_terrains);
  read(j, "train_seed", a.train_seed);
  read(j, "jt_ramp", a.jt_ramp);
  read(j, "jt_return_share", a.jt_return_share);
  a.trained_mujoco = a.method == "standing" ? "" : kMujocoUnrecorded;
  read(j, "trained_mujoco", a.trained_mujoco);
  if (version >= 2) {
    read(j, "frames", a.frames);
    read(j, "phase2_frames", a.phase2_frames);
    read(j, "trained_frames", a.trained_frames);
  } else if (j.contains("frames")) {
    std::string text;
    read(j, "frames", text);
    const size_t plus = text.find('+');
    a.frames = parse_millions(text.substr(0, plus), text);
    if (plus != std::string::npos) a.phase2_frames = parse_millions(text.substr(plus + 1), text);
  }
  return a;
}

json ResultHeader::to_json() const {
  json j = {{"version", version},
            {"protocol", protocol_name(protocol)},
            {"label", label},
            {"agent", agent.to_json()},
            {"seed", seed},
            {"terrain_seed", terrain_seed},
            {"trained_terrain_seed", trained_terrain_seed},
            {"instances", instances},
            {"mujoco", mujoco}};
  if (!study.empty()) j["study"] = study;
  return j;
}

ResultHeader ResultHeader::from_json(const json& j) {
  if (!j.is_object()) throw InputError("a protocol result is a JSON object");
  ResultHeader h;
  h.version = result_version(j);
  std::string protocol;
  read(j, "protocol", protocol);
  h.protocol = parse_protocol(protocol);
  read(j, "label", h.label);
  if (j.contains("agent")) h.agent = AgentInfo::from_json(j.at("agent"), h.version);
  read(j, "seed", h.seed);
  read(j, "terrain_seed", h.terrain_seed);
  read(j, "trained_terrain_seed", h.trained_terrain_seed);
  read(j, "instances", h.instances);
  read(j, "study", h.study);
  read(j, "mujoco", h.mujoco);
  return h;
}

int result_version(const json& j) {
  if (!j.is_object() || !j.contains("version")) return 1;
  const json& v = j.at("version");
  if (!v.is_number_integer() || v.get<long>() < 1 || v.get<long>() > kResultVersion)
    throw InputError("result version " + v.dump() + " is not one this ftquad reads (1 to " +
                     std::to_string(kResultVersion) +
                     (v.is_number_integer() && v.get<long>() > kResultVersion ? "): a newer ftquad wrote it" : ")"));
  return v.get<int>();
}

}  // namespace ftquad::eval
