// The report's inputs: protocol results (each checked through every table alone, so that a
// damaged file is an input error naming it), run folders, curves and gait diagrams.
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/eval/report_parts.h"
#include "ftquad/eval/result.h"

namespace ftquad::eval {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// per_robot (where there is one): lists of one length, of numbers (velocity_after may be null).
bool per_robot_ok(const json& summary) {
  if (!summary.contains("per_robot")) return true;
  const json& robots = summary.at("per_robot");
  if (!robots.is_object() || !robots.contains("level_at_failure") || !robots["level_at_failure"].is_array())
    return false;
  const size_t n = robots.at("level_at_failure").size();
  for (const char* key :
       {"survival", "walking", "velocity_after", "distance_after_m", "level_at_failure", "level_at_end"}) {
    if (!robots.contains(key) || !robots[key].is_array() || robots[key].size() != n) return false;
    for (const auto& v : robots[key])
      if (!v.is_number() && !(v.is_null() && std::string(key) == "velocity_after")) return false;
  }
  return true;
}

json read_result(const fs::path& path) {
  json j;
  try {
    j = json::parse(read_file(path.string()));
  } catch (const json::exception& e) {
    throw InputError("'" + path.string() + "' is not valid JSON: " + e.what());
  }
  const std::string protocol =
      j.is_object() && j.contains("protocol") && j["protocol"].is_string() ? j["protocol"].get<std::string>() : "";
  Protocol kind;
  try {
    kind = parse_protocol(protocol);
  } catch (const InputError&) {
    throw InputError(
        "'" + path.string() + "' is not a protocol result (protocol '" + protocol +
        "'); the report takes results of `ftquad eval --protocol survival|return|multi|lock_modes|tracking`");
  }
  try {
    ResultHeader::from_json(j);  // the version and the agent's fields
  } catch (const InputError& e) {
    throw InputError("'" + path.string() + "': " + e.what());
  }
  // Everything the tables read, so that a damaged file is an input error, not a crash.
  const bool modes = kind == Protocol::kLockModes;
  bool ok = j.contains("label") && j["label"].is_string() && j.contains("agent") && j["agent"].is_object();
  if (ok && modes) {
    for (const char* mode : {"softlock", "hardlock"})
      for (const char* type : {"hip", "thigh", "calf"})
        ok = ok && j.contains("modes") && j["modes"].contains(mode) && j["modes"][mode].contains(type) &&
             j.at("modes")[mode][type].is_object();
  } else if (ok) {
    ok = j.contains("terrains") && j["terrains"].is_object() && j["terrains"].contains("all");
    if (ok)
      for (const auto& [name, row] : j.at("terrains").items()) ok = ok && row.is_object();
    if (ok && kind == Protocol::kSurvival) ok = j["terrains"]["all"].contains("survival_quantiles");
  }
  if (!ok) throw InputError("'" + path.string() + "' is a " + protocol + " result without its label, agent or figures");
  if (!modes && !per_robot_ok(j.at("terrains").at("all")))
    throw InputError("'" + path.string() + "' has per_robot figures that are not lists of numbers of one length");
  // The tables read many more fields: the result alone through all of them, so that one of
  // the wrong type is an input error naming this file (fuzz/fuzz_report.cpp found such).
  try {
    render_report(ReportInputs{{j}, {}, {}}, "", "");
  } catch (const json::exception& e) {
    throw InputError("'" + path.string() + "' has a field the report cannot read: " + e.what());
  }
  return j;
}

std::vector<json> parse_lines(const std::string& text, const std::string& path) {
  std::vector<json> out;
  std::istringstream lines(text);
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    if (line.empty()) continue;
    try {
      out.push_back(json::parse(line));
    } catch (const json::exception&) {
      throw InputError("'" + path + "' line " + std::to_string(n) + " is not JSON");
    }
  }
  return out;
}

RunCurves read_run(const std::string& name, const fs::path& metrics) {
  return {name, parse_lines(read_file(metrics.string()), metrics.string())};
}

void read_path(const fs::path& p, ReportInputs& in, bool top) {
  if (fs::is_directory(p)) {
    if (fs::exists(p / "metrics.jsonl")) {
      in.runs.push_back(read_run(p.filename().string(), p / "metrics.jsonl"));
      return;
    }
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(p)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const auto& e : entries)
      if (fs::is_directory(e) || e.extension() == ".json" || e.extension() == ".svg" || e.extension() == ".jsonl")
        read_path(e, in, false);
    return;
  }
  if (!fs::exists(p)) throw InputError("report input '" + p.string() + "' does not exist");
  if (p.extension() == ".svg") {
    const std::string svg = read_file(p.string());
    if (svg.rfind("<svg", 0) != 0) throw InputError("'" + p.string() + "' is not an SVG drawing");
    in.gaits.emplace_back(p.stem().string(), svg);
  } else if (p.extension() == ".json") {
    in.results.push_back(read_result(p));
  } else if (p.extension() == ".jsonl") {
    in.runs.push_back(read_run(p.stem().string(), p));
  } else if (top) {
    throw InputError("report input '" + p.string() +
                     "' is neither a result (.json), a gait diagram (.svg), a run's curves (.jsonl) nor a run folder");
  }
}
}  // namespace

std::string curve_lines(const std::string& metrics_jsonl) {
  std::string out;
  for (const json& line : parse_lines(metrics_jsonl, "metrics.jsonl")) {
    json kept;
    for (const auto& c : curve_metrics())
      if (line.contains(c.key)) kept[c.key] = line[c.key];
    if (line.contains("check") && line.at("check").contains("forward_velocity"))
      kept["check"]["forward_velocity"] = line["check"]["forward_velocity"];
    if (kept.empty() || !line.contains("frames")) continue;
    kept["frames"] = line["frames"];
    out += kept.dump() + "\n";
  }
  return out;
}

ReportInputs read_report_inputs(const std::vector<std::string>& paths) {
  if (paths.empty()) throw InputError("the report needs results, run folders or gait diagrams to show");
  ReportInputs in;
  for (const auto& p : paths) read_path(p, in, true);
  return in;
}
}  // namespace ftquad::eval
