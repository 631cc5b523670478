// Table III's lock modes in simulation, several joints locked at once and command tracking.
#include <optional>

#include "ftquad/eval/report_tables.h"

namespace ftquad::eval {

using nlohmann::json;
using namespace tables;

namespace {

std::optional<std::vector<double>> paper_table3(const std::string& env) {
  const json& t = paper_figures().at("table3");
  if (!t.contains(env)) return std::nullopt;
  return paper_row(t.at(env));
}

}  // namespace

Table tables::multi_table(const ReportInputs& in) {
  Table t{"multi",
          "Multiple joints locked at once",
          "Never seen in training; all terrains together. Walking survival stops at a fall or a stall, survival at a "
          "fall only (% of S); mean over the seeds given.",
          {"Agent", "Seeds", "Joints", "Placement", "Instances", "Walking avg %", "Walking P25 %", "Walking P50 %",
           "Distance after", "Survival avg %", "P25 %", "P50 %", "Velocity after", "Heading drift (deg)"},
          {}};
  auto all = [](const json& r) -> const json& { return r.at("terrains").at("all"); };
  for (const SeedGroup& g : seed_groups(in, Protocol::kMulti)) {
    const json& first = *g.results.front();
    std::vector<std::string> cells = {agent_name(first), std::to_string(g.results.size()), num(first, "joints"),
                                      first.value("placement", "")};
    for (const char* key : {"instances", "walking_avg", "walking_p25", "walking_p50", "distance_after_m",
                            "survival_avg", "survival_p25", "survival_p50", "velocity_after", "heading_drift_deg"})
      cells.push_back(group_mean(g, all, key, std::string(key) == "instances" ? 6 : 3));
    t.rows.push_back(cells);
  }
  return t;
}

Table tables::lock_table(const ReportInputs& in) {
  Table t{
      "lock_modes",
      "Lock modes (Table III in simulation)",
      "Walking survival % / survival % after the failure (walking stops at a fall or a stall, survival at a fall). "
      "Softlock: the PD target of the failed joint is clamped into its failure range; hardlock: its range is (as in "
      "training). In brackets: the paper's physical tests, which count a robot that stalls or falls as failed "
      "(hardlock: calf only).",
      {"Agent", "Softlock hip", "Softlock thigh", "Softlock calf", "Hardlock hip", "Hardlock thigh", "Hardlock calf"},
      {}};
  for (const json* r : of_protocol(in, Protocol::kLockModes)) {
    const auto paper = paper_table3(agent_of(*r).trained_env);
    std::vector<std::string> cells = {agent_name(*r)};
    int k = 0;
    for (const char* mode : {"softlock", "hardlock"})
      for (const char* type : {"hip", "thigh", "calf"}) {
        const json& row = r->at("modes").at(mode).at(type);
        const std::string ours = num(row, "walking_avg") + " / " + num(row, "survival_avg");
        cells.push_back(paper ? with_paper(ours, (*paper)[k]) : ours);
        ++k;
      }
    t.rows.push_back(cells);
  }
  return t;
}

Table tables::tracking_table(const ReportInputs& in) {
  Table t{"tracking",
          "Velocity command tracking",
          "Mean absolute error of the measured velocity against the command over the protocol's grid of commands "
          "(vx and vy in m/s in the body frame, yaw rate in rad/s), before and from the failure (with the result's "
          "env); robots that fell count until their fall.",
          {"Agent", "Terrain", "Instances", "Fell", "vx error", "vy error", "Yaw-rate error", "vx error after",
           "vy error after", "Yaw-rate error after"},
          {}};
  for (const json* r : of_protocol(in, Protocol::kTracking))
    for (const auto& [terrain, row] : r->at("terrains").items()) {
      std::vector<std::string> cells = {agent_name(*r), terrain, num(row, "instances", 6), num(row, "fell", 6)};
      for (const char* part : {"before", "after"})
        for (const char* key : {"vx_abs_error", "vy_abs_error", "yaw_rate_abs_error"})
          cells.push_back(row.contains(part) ? num(row.at(part), key) : "–");
      t.rows.push_back(cells);
    }
  return t;
}

}  // namespace ftquad::eval
