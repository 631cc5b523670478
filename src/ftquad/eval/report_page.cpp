// The report's page: the tables as HTML and Markdown, the figures as inline SVG, the style
// sheet (report.css) inlined, nothing to run and nothing fetched.
#include <algorithm>
#include <map>
#include <sstream>

#include "embedded/report_css.h"
#include "ftquad/common/error.h"
#include "ftquad/eval/report_parts.h"
#include "ftquad/eval/result.h"
#include "ftquad/eval/stats.h"
#include "ftquad/eval/svg.h"

namespace ftquad::eval {

using nlohmann::json;

namespace {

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

std::string budget_figure(const ReportInputs& in) {
  Series jt{"[JT] CNN / [T]", {}}, ss{"[SS] CNN B/2+B/2 / [T]", {}};
  for (const auto& [frames, p] : budget_points(in)) {
    if (!p.returns.count("T") || mean(p.returns.at("T")) == 0) continue;
    const double den = mean(p.returns.at("T"));
    if (p.returns.count("JT")) jt.points.emplace_back(frames, mean(p.returns.at("JT")) / den);
    if (p.returns.count("SS")) ss.points.emplace_back(frames, mean(p.returns.at("SS")) / den);
  }
  if (jt.points.empty() && ss.points.empty()) return "";
  std::vector<Series> series;
  for (const Series* sr : {&jt, &ss})
    if (!sr->points.empty()) series.push_back(*sr);
  return "<h2 id=\"budget_chart\">[JT] over [T] against the budget</h2>\n<div class=\"charts\">\n" +
         line_chart("return over [T]'s at the same frames (FailureEnv)", "frames (M)", "ratio", series) + "</div>\n";
}
}  // namespace

const std::vector<Curve>& curve_metrics() {
  static const std::vector<Curve> metrics = {
      {"mean_reward", "mean return of the episodes that ended (10-iteration mean)", "return", 10},
      {"forward_velocity", "forward velocity (10-iteration mean)", "m/s", 10},
      {"alpha", "alpha", "alpha", 1},
      {"beta", "beta", "beta", 1}};
  return metrics;
}

namespace {

std::string curves(const ReportInputs& in) {
  if (in.runs.empty()) return "";
  std::string s = "<h2 id=\"curves\">Training curves</h2>\n<div class=\"charts\">\n";
  for (const auto& [key, title, y_label, window] : curve_metrics()) {
    std::vector<Series> series;
    for (const auto& run : in.runs) {
      std::vector<double> frames, values;
      for (const auto& l : run.lines)
        if (l.contains(key) && l[key].is_number() && l.contains("frames")) {
          frames.push_back(l.at("frames").get<double>() / 1e6);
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
      if (l.contains("check"))
        sr.points.emplace_back(l.at("frames").get<double>() / 1e6, l.at("check").at("forward_velocity").get<double>());
    if (!sr.points.empty()) checks.push_back(sr);
  }
  if (!checks.empty()) s += line_chart("deterministic check: forward velocity (m/s)", "frames (M)", "m/s", checks);
  return s + "</div>\n";
}

std::string survival_figures(const ReportInputs& in) {
  const auto results = of_protocol(in, Protocol::kSurvival);
  if (results.empty()) return "";
  std::vector<Series> cdf;
  std::vector<std::string> groups;
  std::vector<std::vector<double>> velocities;
  for (const json* r : results) {
    const json& all = r->at("terrains").at("all");
    for (const auto& [key, clock] :
         {std::pair{"walking_quantiles", "walking"}, std::pair{"survival_quantiles", "survival"}}) {
      if (!all.contains(key)) continue;
      Series s{agent_name(*r) + ", " + clock, {}};
      const auto& q = all[key];
      for (size_t p = 0; p < q.size(); ++p) s.points.emplace_back(q[p].get<double>(), static_cast<double>(p));
      cdf.push_back(s);
    }
    groups.push_back(agent_name(*r));
    velocities.push_back({all.at("velocity_before").get<double>(), all.at("velocity_after").get<double>()});
  }
  return "<h2 id=\"survival\">Survival and velocity</h2>\n<div class=\"charts\">\n" +
         line_chart("walking survival and survival after the failure (CDF)", "time (% of S)",
                    "% of instances at or below", cdf) +
         bar_chart("forward velocity before and after the failure", "m/s", groups, {"before", "after"}, velocities,
                   760) +
         "</div>\n";
}

std::string gaits(const ReportInputs& in) {
  if (in.gaits.empty()) return "";
  std::string s = "<h2 id=\"gait\">Gait patterns</h2>\n";
  for (const auto& [name, svg] : in.gaits)
    s += "<figure>" + svg + "<figcaption>" + xml_escape(name) + "</figcaption></figure>\n";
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

// report.css with its rules on one line, as the page has always carried them.
std::string style_sheet() {
  std::string css = kReportCss;
  css.erase(std::remove(css.begin(), css.end(), '\n'), css.end());
  return css;
}

// Which MuJoCo ran the results and trained their agents: on terrain the versions step the
// same model differently, so a figure is only compared with figures of its own version.
std::string physics_line(const ReportInputs& in) {
  std::map<std::string, int> evaluated, trained;
  for (const json& r : in.results) {
    const ResultHeader h = ResultHeader::from_json(r);
    ++evaluated[h.mujoco];
    if (!h.agent.trained_mujoco.empty()) ++trained[h.agent.trained_mujoco];
  }
  if (evaluated.empty()) return "";
  auto counts = [](const std::map<std::string, int>& m) {
    std::string s;
    for (const auto& [version, n] : m) s += (s.empty() ? "" : ", ") + version + " (" + std::to_string(n) + ")";
    return s;
  };
  if (evaluated.size() == 1 && trained.size() <= 1 &&
      (trained.empty() || trained.begin()->first == evaluated.begin()->first))
    return "Physics: every result here was evaluated under MuJoCo " + evaluated.begin()->first +
           ", and every trained agent trained under it.";
  return "Physics: these results mix MuJoCo versions (evaluated under " + counts(evaluated) + "; trained under " +
         counts(trained) + "); compare a figure only with figures of its own version.";
}

}  // namespace

Report render_report(const ReportInputs& in, const std::string& title, const std::string& preface) {
  Report r;
  const std::string physics = physics_line(in);
  const std::string opening = preface + (preface.empty() || physics.empty() ? "" : "\n\n") + physics;
  r.markdown = "# " + title + "\n\n" + (opening.empty() ? "" : opening + "\n\n");
  r.html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + xml_escape(title) +
           "</title>\n<style>" + style_sheet() + "</style></head><body>\n<h1>" + xml_escape(title) + "</h1>\n" +
           paragraphs(opening);
  for (const auto& t : report_tables(in)) {
    r.markdown += markdown_table(t);
    r.html += html_table(t);
  }
  r.html += budget_figure(in) + survival_figures(in) + curves(in) + gaits(in) + "</body></html>\n";
  if (!in.gaits.empty() || !in.runs.empty() || !of_protocol(in, Protocol::kSurvival).empty())
    r.markdown +=
        "Figures (training curves, survival CDFs, velocities, gait diagrams): see the HTML report beside this file.\n";
  return r;
}

Report make_report(const ReportInputs& in, const std::string& title, const std::string& preface) {
  try {
    return render_report(in, title, preface);
  } catch (
      const json::exception& e) {  // each result passed alone (read_result): together they did not, or a run's curves
    throw InputError(std::string("the report cannot read these inputs together: ") + e.what());
  }
}

}  // namespace ftquad::eval
