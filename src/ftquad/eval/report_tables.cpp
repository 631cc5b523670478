// The report's tables: the helpers they share, and the tables in the page's order.
#include "ftquad/eval/report_tables.h"

#include <algorithm>
#include <cmath>

#include "embedded/paper_figures_json.h"
#include "ftquad/eval/stats.h"
#include "ftquad/eval/svg.h"
#include "ftquad/rl/runner/schedule.h"

namespace ftquad::eval {

using nlohmann::json;

namespace tables {

std::string num(const json& row, const char* key, int digits) {
  return row.contains(key) && row[key].is_number() ? fmt(row[key].get<double>(), digits) : "–";
}

std::string env_name(const std::string& env) { return env == "failure" ? "FailureEnv" : "BaseEnv"; }

AgentInfo agent_of(const json& r) { return AgentInfo::from_json(r.at("agent"), result_version(r)); }

bool fixed_ramp(const AgentInfo& a) {
  return !a.jt_ramp.empty() && rl::parse_ramp_kind(a.jt_ramp) == rl::RampKind::kIterations;
}

std::string recipe_name(const json& r) {
  const AgentInfo a = agent_of(r);
  return r.at("label").get<std::string>() + (fixed_ramp(a) ? ", fixed ramp" : "") +
         (a.jt_return_share > 0 ? ", return criterion" : "");
}

const json& paper_figures() {
  static const json figures = json::parse(kPaperFigures);
  return figures;
}

std::vector<double> paper_row(const json& row) {
  std::vector<double> v;
  for (const json& x : row) v.push_back(x.is_null() ? NAN : x.get<double>());
  return v;
}

std::string with_paper(const std::string& ours, double paper) {
  return std::isnan(paper) ? ours : ours + " (" + fmt(paper) + ")";
}

std::vector<SeedGroup> seed_groups(const ReportInputs& in, Protocol protocol) {
  std::vector<SeedGroup> groups;
  for (const json* r : of_protocol(in, protocol)) {
    // Everything but the training seed must match for the episodes to be the same.
    const std::string agent = agent_name(*r);
    const std::string setup = (*r).value("placement", "") + "|" + num(*r, "joints") + "|" + num(*r, "seed", 12) + "|" +
                              num(*r, "instances", 12) + "|" + num(*r, "after_s") + "|" + num(*r, "terrain_seed", 12) +
                              "|" + num(*r, "stall_window_s") + "|" + num(*r, "stall_speed");
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const SeedGroup& g) { return g.agent == agent && g.setup == setup; });
    if (it == groups.end()) it = groups.insert(groups.end(), SeedGroup{agent, setup, {}});
    it->results.push_back(r);
  }
  return groups;
}

std::string group_mean(const SeedGroup& g, const std::function<const json&(const json&)>& row, const char* key,
                       int digits) {
  std::vector<double> v;
  for (const json* r : g.results)
    if (row(*r).contains(key) && row(*r)[key].is_number()) v.push_back(row(*r)[key].get<double>());
  return v.empty() ? "–" : fmt(mean(v), digits);
}

}  // namespace tables

using namespace tables;

std::string agent_name(const json& r) { return recipe_name(r) + " (" + env_name(agent_of(r).trained_env) + ")"; }

std::vector<const json*> of_protocol(const ReportInputs& in, Protocol protocol, const std::string& study) {
  std::vector<const json*> out;
  for (const auto& r : in.results)
    if (r.at("protocol") == protocol_name(protocol) && r.value("study", "") == study) out.push_back(&r);
  return out;
}

std::vector<Table> report_tables(const ReportInputs& in) {
  std::vector<Table> all = {table1(in),      returns_table(in), table2(in),    table2_difference(in),
                            level_table(in), multi_table(in),   lock_table(in)};
  if (!of_protocol(in, Protocol::kReturn, "budget").empty()) all.insert(all.begin() + 1, budget_table(in));
  if (!of_protocol(in, Protocol::kTracking).empty()) all.push_back(tracking_table(in));
  return all;
}

}  // namespace ftquad::eval
