#include "ftquad/eval/report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/eval/protocols.h"
#include "ftquad/eval/stats.h"
#include "ftquad/eval/svg.h"

namespace ftquad::eval {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---- inputs ----

json read_result(const fs::path& path) {
  json j;
  try {
    j = json::parse(read_file(path.string()));
  } catch (const json::exception& e) {
    throw InputError("'" + path.string() + "' is not valid JSON: " + e.what());
  }
  const auto& names = protocol_names();
  const std::string protocol = j.is_object() && j.contains("protocol") && j["protocol"].is_string() ? j["protocol"].get<std::string>() : "";
  if (std::find(names.begin(), names.end(), protocol) == names.end())
    throw InputError("'" + path.string() + "' is not a protocol result (protocol '" + protocol +
                     "'); the report takes results of `ftquad eval --protocol survival|return|multi|lock_modes`");
  // Everything the tables read, so that a damaged file is an input error, not a crash.
  const bool modes = protocol == "lock_modes";
  bool ok = j.contains("label") && j["label"].is_string() && j.contains("agent") && j["agent"].is_object();
  if (ok && modes) {
    for (const char* mode : {"softlock", "hardlock"})
      for (const char* type : {"hip", "thigh", "calf"})
        ok = ok && j.contains("modes") && j["modes"].contains(mode) && j["modes"][mode].contains(type) &&
             j["modes"][mode][type].is_object();
  } else if (ok) {
    ok = j.contains("terrains") && j["terrains"].is_object() && j["terrains"].contains("all");
    if (ok)
      for (const auto& [name, row] : j["terrains"].items()) ok = ok && row.is_object();
    if (ok && protocol == "survival") ok = j["terrains"]["all"].contains("survival_quantiles");
  }
  if (!ok) throw InputError("'" + path.string() + "' is a " + protocol + " result without its label, agent or figures");
  return j;
}

RunCurves read_run(const fs::path& dir) {
  RunCurves run{dir.filename().string(), {}};
  std::istringstream lines(read_file((dir / "metrics.jsonl").string()));
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    if (line.empty()) continue;
    try {
      run.lines.push_back(json::parse(line));
    } catch (const json::exception&) {
      throw InputError("'" + (dir / "metrics.jsonl").string() + "' line " + std::to_string(n) + " is not JSON");
    }
  }
  return run;
}

void read_path(const fs::path& p, ReportInputs& in, bool top) {
  if (fs::is_directory(p)) {
    if (fs::exists(p / "metrics.jsonl")) {
      in.runs.push_back(read_run(p));
      return;
    }
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(p)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const auto& e : entries)
      if (fs::is_directory(e) || e.extension() == ".json" || e.extension() == ".svg") read_path(e, in, false);
    return;
  }
  if (!fs::exists(p)) throw InputError("report input '" + p.string() + "' does not exist");
  if (p.extension() == ".svg") {
    const std::string svg = read_file(p.string());
    if (svg.rfind("<svg", 0) != 0) throw InputError("'" + p.string() + "' is not an SVG drawing");
    in.gaits.emplace_back(p.stem().string(), svg);
  } else if (p.extension() == ".json") {
    in.results.push_back(read_result(p));
  } else if (top) {
    throw InputError("report input '" + p.string() + "' is neither a result (.json), a gait diagram (.svg) nor a run folder");
  }
}

// ---- tables ----

struct Table {
  std::string id, title, note;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::string html_table(const Table& t) {
  std::string s = "<h2 id=\"" + t.id + "\">" + xml_escape(t.title) + "</h2>\n";
  if (!t.note.empty()) s += "<p>" + xml_escape(t.note) + "</p>\n";
  s += "<table><tr>";
  for (const auto& h : t.header) s += "<th>" + xml_escape(h) + "</th>";
  s += "</tr>\n";
  for (const auto& r : t.rows) {
    s += "<tr>";
    for (const auto& c : r) s += "<td>" + xml_escape(c) + "</td>";
    s += "</tr>\n";
  }
  if (t.rows.empty()) s += "<tr><td colspan=\"" + std::to_string(t.header.size()) + "\">no results given</td></tr>\n";
  return s + "</table>\n";
}

std::string markdown_table(const Table& t) {
  std::string s = "## " + t.title + "\n\n";
  if (!t.note.empty()) s += t.note + "\n\n";
  if (t.rows.empty()) return s + "(no results given)\n\n";
  s += "|";
  for (const auto& h : t.header) s += " " + h + " |";
  s += "\n|";
  for (size_t i = 0; i < t.header.size(); ++i) s += " --- |";
  s += "\n";
  for (const auto& r : t.rows) {
    s += "|";
    for (const auto& c : r) s += " " + c + " |";
    s += "\n";
  }
  return s + "\n";
}

std::string num(const json& row, const char* key, int digits = 3) {
  return row.contains(key) && row[key].is_number() ? fmt(row[key].get<double>(), digits) : "–";
}

std::string env_name(const std::string& env) { return env == "failure" ? "FailureEnv" : "BaseEnv"; }

std::string agent_name(const json& r) {
  return r["label"].get<std::string>() + " (" + env_name(r["agent"].value("trained_env", "")) + ")";
}

std::vector<const json*> of_protocol(const ReportInputs& in, const std::string& protocol) {
  std::vector<const json*> out;
  for (const auto& r : in.results)
    if (r["protocol"] == protocol) out.push_back(&r);
  return out;
}

// Phase-1 (or only) budget of "4M" / "2M+2M", in millions.
double first_budget(const json& r) { return std::atof(r["agent"].value("frames", "0").c_str()); }

// The paper's columns of Table I, and its figures (BaseEnv, FailureEnv).
struct PaperColumn {
  std::string key, title;
  double base, failure;
};
const std::vector<PaperColumn>& paper_table1() {
  static const std::vector<PaperColumn> c = {
      {"T full", "[T] B", 1, 1},           {"T half", "[T] B/2", 0.92, 0.85},
      {"JT cnn", "[JT] CNN B", 0.89, 0.97}, {"JT tcn", "[JT] TCN B", 0.92, 0.85},
      {"SS cnn half", "[SS] CNN B/2+B/2", 0.15, 0.20}, {"SS tcn half", "[SS] TCN B/2+B/2", 0.77, 0.73},
      {"SS cnn full", "[SS] CNN B+B", 0.85, 0.81},     {"SS tcn full", "[SS] TCN B+B", 0.93, 0.84}};
  return c;
}

Table table1(const ReportInputs& in) {
  Table t{"table1", "Table I: normalised return", "", {"Environment"}, {}};
  t.note = "Mean episode return on paired episodes (every terrain given), over the return of the teacher each agent was "
           "trained from (the mu + pi stored in the same checkpoint); [T] B/2 over [T] B. In brackets: the paper's figure "
           "(B = 600M frames there).";
  for (const auto& c : paper_table1()) t.header.push_back(c.title);
  for (const std::string env : {"base", "failure"}) {
    std::map<std::string, const json*> cells;
    // B is the largest teacher budget of either env: an env whose [T] B is not there yet
    // must not show its [T] B/2 as B.
    double teacher_budget = 0;
    for (const json* r : of_protocol(in, "return"))
      if ((*r)["agent"]["method"] == "teacher") teacher_budget = std::max(teacher_budget, first_budget(*r));
    const json* full_teacher = nullptr;
    for (const json* r : of_protocol(in, "return")) {
      const json& a = (*r)["agent"];
      if ((*r)["env"] != env || a["trained_env"] != env) continue;
      const std::string method = a["method"] == "teacher" ? "T" : a["method"] == "jt" ? "JT" : "SS";
      const bool half = method != "JT" && teacher_budget > 0 && first_budget(*r) < teacher_budget;
      std::string key = method;
      if (method != "T") key += " " + a["adaptor"].get<std::string>();
      if (method != "JT") key += half ? " half" : " full";
      cells[key] = r;
      if (key == "T full") full_teacher = r;
    }
    if (cells.empty()) continue;
    std::vector<std::string> row = {env_name(env)};
    for (const auto& c : paper_table1()) {
      const double paper = env == "base" ? c.base : c.failure;
      std::string cell = "–";
      if (cells.count(c.key)) {
        const json& all = (*cells[c.key])["terrains"]["all"];
        if (all.contains("normalized_return")) cell = num(all, "normalized_return", 3);
        else if (full_teacher) cell = fmt(all["mean_return"].get<double>() / (*full_teacher)["terrains"]["all"]["mean_return"].get<double>(), 3);
      }
      row.push_back(cell + " (" + fmt(paper, 2) + ")");
    }
    t.rows.push_back(row);
  }
  return t;
}

Table returns_table(const ReportInputs& in) {
  Table t{"returns", "Returns", "All terrains together; the teacher is the mu + pi of the agent's own checkpoint.",
          {"Agent", "Evaluated in", "Instances", "Return", "Teacher's return", "Normalised"}, {}};
  for (const json* r : of_protocol(in, "return")) {
    const json& all = (*r)["terrains"]["all"];
    t.rows.push_back({agent_name(*r), env_name((*r)["env"]), num(all, "instances", 6), num(all, "mean_return"),
                      num(all, "teacher_return"), num(all, "normalized_return", 3)});
  }
  return t;
}

// The paper's Table II: (before, after, avg, p25, p50) per agent env and terrain; p25/p50 of
// BaseEnv on smooth slopes are not legible in the paper.
std::optional<std::vector<double>> paper_table2(const std::string& env, const std::string& terrain) {
  static const std::map<std::string, std::vector<double>> v = {
      {"base/smooth_slope", {0.56, 0.45, 51.4, NAN, NAN}}, {"base/rough_slope", {0.55, 0.41, 44.4, 4.7, 20.7}},
      {"base/discrete", {0.54, 0.41, 40.8, 4.4, 17.5}},    {"base/all", {0.55, 0.42, 44.7, 5.0, 21.4}},
      {"failure/smooth_slope", {0.59, 0.52, 69.3, 20.1, 100.0}}, {"failure/rough_slope", {0.57, 0.47, 59.1, 11.7, 81.0}},
      {"failure/discrete", {0.55, 0.44, 45.8, 6.6, 31.0}},       {"failure/all", {0.57, 0.47, 56.5, 10.8, 59.0}}};
  const auto it = v.find(env + "/" + terrain);
  if (it == v.end()) return std::nullopt;
  return it->second;
}

std::string with_paper(const std::string& ours, double paper) {
  return std::isnan(paper) ? ours : ours + " (" + fmt(paper) + ")";
}

Table table2(const ReportInputs& in) {
  Table t{"table2", "Table II: one joint locked at a random time",
          "Forward velocity (m/s) before and after the failure, survival time after it as % of the window S. In brackets: "
          "the paper's figure for an agent of the same training env.",
          {"Agent", "Terrain", "Instances", "Velocity before", "Velocity after", "Survival avg %", "P25 %", "P50 %",
           "Fell before failure"},
          {}};
  for (const json* r : of_protocol(in, "survival"))
    for (const auto& [terrain, row] : (*r)["terrains"].items()) {
      const auto paper = paper_table2((*r)["agent"].value("trained_env", ""), terrain);
      std::vector<std::string> cells = {agent_name(*r), terrain, num(row, "instances", 6)};
      const char* keys[] = {"velocity_before", "velocity_after", "survival_avg", "survival_p25", "survival_p50"};
      for (int k = 0; k < 5; ++k) cells.push_back(paper ? with_paper(num(row, keys[k]), (*paper)[k]) : num(row, keys[k]));
      cells.push_back(num(row, "fell_before_failure", 6));
      t.rows.push_back(cells);
    }
  return t;
}

Table multi_table(const ReportInputs& in) {
  Table t{"multi", "Multiple joints locked at once", "Never seen in training; all terrains together.",
          {"Agent", "Joints", "Placement", "Instances", "Survival avg %", "P25 %", "P50 %", "Velocity after",
           "Heading drift (deg)"},
          {}};
  for (const json* r : of_protocol(in, "multi")) {
    const json& all = (*r)["terrains"]["all"];
    t.rows.push_back({agent_name(*r), num(*r, "joints"), (*r).value("placement", ""), num(all, "instances", 6),
                      num(all, "survival_avg"), num(all, "survival_p25"), num(all, "survival_p50"),
                      num(all, "velocity_after"), num(all, "heading_drift_deg")});
  }
  return t;
}

Table lock_table(const ReportInputs& in) {
  Table t{"lock_modes", "Lock modes (Table III in simulation)",
          "Average survival % after the failure. Softlock: the PD target of the failed joint is clamped into its failure "
          "range; hardlock: its range is (as in training). In brackets: the paper's physical tests (hardlock: calf only).",
          {"Agent", "Softlock hip", "Softlock thigh", "Softlock calf", "Hardlock hip", "Hardlock thigh", "Hardlock calf"},
          {}};
  static const std::map<std::string, std::vector<double>> paper = {{"failure", {100, 100, 100, NAN, NAN, 100}},
                                                                  {"base", {100, 20, 5, NAN, NAN, 35}}};
  for (const json* r : of_protocol(in, "lock_modes")) {
    const auto it = paper.find((*r)["agent"].value("trained_env", ""));
    std::vector<std::string> cells = {agent_name(*r)};
    int k = 0;
    for (const char* mode : {"softlock", "hardlock"})
      for (const char* type : {"hip", "thigh", "calf"}) {
        const std::string ours = num((*r)["modes"][mode][type], "survival_avg");
        cells.push_back(it != paper.end() ? with_paper(ours, it->second[k]) : ours);
        ++k;
      }
    t.rows.push_back(cells);
  }
  return t;
}

// ---- figures ----

std::string curves(const ReportInputs& in) {
  if (in.runs.empty()) return "";
  std::string s = "<h2 id=\"curves\">Training curves</h2>\n<div class=\"charts\">\n";
  struct Curve {
    std::string key, title, y_label;
    size_t window;  // trailing mean over this many iterations (1: as logged)
  };
  const std::vector<Curve> metrics = {
      {"mean_reward", "mean return of the episodes that ended (10-iteration mean)", "return", 10},
      {"forward_velocity", "forward velocity (10-iteration mean)", "m/s", 10},
      {"alpha", "alpha", "alpha", 1},
      {"beta", "beta", "beta", 1}};
  for (const auto& [key, title, y_label, window] : metrics) {
    std::vector<Series> series;
    for (const auto& run : in.runs) {
      std::vector<double> frames, values;
      for (const auto& l : run.lines)
        if (l.contains(key) && l[key].is_number() && l.contains("frames")) {
          frames.push_back(l["frames"].get<double>() / 1e6);
          values.push_back(l[key].get<double>());
        }
      values = trailing_mean(values, window);  // one iteration's figures are noisy
      Series sr{run.name, {}};
      for (size_t k = 0; k < frames.size(); ++k) sr.points.emplace_back(frames[k], values[k]);
      series.push_back(sr);
    }
    s += line_chart(title, "frames (M)", y_label, series);
  }
  std::vector<Series> checks;
  for (const auto& run : in.runs) {
    Series sr{run.name, {}};
    for (const auto& l : run.lines)
      if (l.contains("check")) sr.points.emplace_back(l["frames"].get<double>() / 1e6, l["check"]["forward_velocity"].get<double>());
    if (!sr.points.empty()) checks.push_back(sr);
  }
  if (!checks.empty()) s += line_chart("deterministic check: forward velocity (m/s)", "frames (M)", "m/s", checks);
  return s + "</div>\n";
}

std::string survival_figures(const ReportInputs& in) {
  const auto results = of_protocol(in, "survival");
  if (results.empty()) return "";
  std::vector<Series> cdf;
  std::vector<std::string> groups;
  std::vector<std::vector<double>> velocities;
  for (const json* r : results) {
    const json& all = (*r)["terrains"]["all"];
    Series s{agent_name(*r), {}};
    const auto& q = all["survival_quantiles"];
    for (size_t p = 0; p < q.size(); ++p) s.points.emplace_back(q[p].get<double>(), static_cast<double>(p));
    cdf.push_back(s);
    groups.push_back(agent_name(*r));
    velocities.push_back({all["velocity_before"].get<double>(), all["velocity_after"].get<double>()});
  }
  return "<h2 id=\"survival\">Survival and velocity</h2>\n<div class=\"charts\">\n" +
         line_chart("survival after the failure (CDF)", "survival time (% of S)", "% of instances at or below", cdf) +
         bar_chart("forward velocity before and after the failure", "m/s", groups, {"before", "after"}, velocities, 760) +
         "</div>\n";
}

std::string gaits(const ReportInputs& in) {
  if (in.gaits.empty()) return "";
  std::string s = "<h2 id=\"gait\">Gait patterns</h2>\n";
  for (const auto& [name, svg] : in.gaits) s += "<figure>" + svg + "<figcaption>" + xml_escape(name) + "</figcaption></figure>\n";
  return s;
}

// Markdown paragraphs -> HTML paragraphs (text only; backticks become code).
std::string paragraphs(const std::string& md) {
  std::string out, para;
  std::istringstream in(md + "\n\n");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) {
      para += (para.empty() ? "" : " ") + line;
      continue;
    }
    if (para.empty()) continue;
    std::string p = xml_escape(para), html;
    bool code = false;
    for (char c : p) html += c == '`' ? ((code = !code) ? "<code>" : "</code>") : std::string(1, c);
    out += "<p>" + html + "</p>\n";
    para.clear();
  }
  return out;
}

}  // namespace

ReportInputs read_report_inputs(const std::vector<std::string>& paths) {
  if (paths.empty()) throw InputError("the report needs results, run folders or gait diagrams to show");
  ReportInputs in;
  for (const auto& p : paths) read_path(p, in, true);
  return in;
}

Report make_report(const ReportInputs& in, const std::string& title, const std::string& preface) {
  const std::vector<Table> tables = {table1(in), returns_table(in), table2(in), multi_table(in), lock_table(in)};
  Report r;
  r.markdown = "# " + title + "\n\n" + (preface.empty() ? "" : preface + "\n\n");
  r.html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + xml_escape(title) +
           "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
           "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 8px;"
           "text-align:right}td:first-child,th:first-child{text-align:left}th{background:#f0f0f0}"
           ".charts svg{margin:0.5em 1em 0.5em 0}figure{margin:1em 0}</style></head><body>\n<h1>" +
           xml_escape(title) + "</h1>\n" + paragraphs(preface);
  for (const auto& t : tables) {
    r.markdown += markdown_table(t);
    r.html += html_table(t);
  }
  r.html += survival_figures(in) + curves(in) + gaits(in) + "</body></html>\n";
  if (!in.gaits.empty() || !in.runs.empty() || !of_protocol(in, "survival").empty())
    r.markdown += "Figures (training curves, survival CDFs, velocities, gait diagrams): see the HTML report beside this file.\n";
  return r;
}

}  // namespace ftquad::eval
