// The report's tables: the paper's Tables I-III beside ours, the returns, the budget series,
// the difference between the envs' agents and the per-level and multi-joint tables.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "embedded/paper_figures_json.h"
#include "ftquad/common/error.h"
#include "ftquad/eval/report_parts.h"
#include "ftquad/eval/result.h"
#include "ftquad/eval/stats.h"
#include "ftquad/eval/svg.h"
#include "ftquad/rl/algorithm/method.h"
#include "ftquad/rl/runner/schedule.h"

namespace ftquad::eval {

using nlohmann::json;

namespace {

std::string num(const json& row, const char* key, int digits = 3) {
  return row.contains(key) && row[key].is_number() ? fmt(row[key].get<double>(), digits) : "–";
}

std::string env_name(const std::string& env) { return env == "failure" ? "FailureEnv" : "BaseEnv"; }

AgentInfo agent_of(const json& r) { return AgentInfo::from_json(r.at("agent"), result_version(r)); }

// A [JT] agent whose alpha ramps over a fixed number of iterations (train.jt.ramp), not the budget.
bool fixed_ramp(const AgentInfo& a) {
  return !a.jt_ramp.empty() && rl::parse_ramp_kind(a.jt_ramp) == rl::RampKind::kIterations;
}

// The agent's name less its training env: what Table II's difference pairs across envs.
std::string recipe_name(const json& r) {
  const AgentInfo a = agent_of(r);
  return r.at("label").get<std::string>() + (fixed_ramp(a) ? ", fixed ramp" : "") +
         (a.jt_return_share > 0 ? ", return criterion" : "");
}

}  // namespace

std::string agent_name(const json& r) { return recipe_name(r) + " (" + env_name(agent_of(r).trained_env) + ")"; }

std::vector<const json*> of_protocol(const ReportInputs& in, Protocol protocol, const std::string& study) {
  std::vector<const json*> out;
  for (const auto& r : in.results)
    if (r.at("protocol") == protocol_name(protocol) && r.value("study", "") == study) out.push_back(&r);
  return out;
}

namespace {

// The paper's figures (paper_figures.json, its one citation there): Table I's ratio, Table
// II's (before, after, avg, p25, p50) and Table III's success rates; NaN where it has none.
const json& paper_figures() {
  static const json figures = json::parse(kPaperFigures);
  return figures;
}

std::vector<double> paper_row(const json& row) {
  std::vector<double> v;
  for (const json& x : row) v.push_back(x.is_null() ? NAN : x.get<double>());
  return v;
}

double paper_table1(const std::string& column, const std::string& env) {
  const json& t = paper_figures().at("table1");
  return t.contains(column) ? t.at(column).at(env).get<double>() : NAN;
}

std::optional<std::vector<double>> paper_table2(const std::string& env, const std::string& terrain) {
  const json& t = paper_figures().at("table2");
  const std::string key = env + "/" + terrain;
  if (!t.contains(key)) return std::nullopt;
  return paper_row(t.at(key));
}

std::optional<std::vector<double>> paper_table3(const std::string& env) {
  const json& t = paper_figures().at("table3");
  if (!t.contains(env)) return std::nullopt;
  return paper_row(t.at(env));
}

// Table I's columns and the column each is divided by (the independent teacher of the same
// env: [T] B, or [T] B/2 for the [SS] student distilled from it).
struct Column {
  std::string key, title, denominator;
};
const std::vector<Column>& table1_columns() {
  static const std::vector<Column> c = {{"T full", "[T] B", "T full"},
                                        {"T half", "[T] B/2", "T full"},
                                        {"JT cnn", "[JT] CNN B, budget ramp", "T full"},
                                        {"JT tcn", "[JT] TCN B", "T full"},
                                        {"JT cnn iterations", "[JT] CNN B, fixed ramp", "T full"},
                                        {"JT cnn return", "[JT] CNN B, return criterion", "T full"},
                                        {"SS cnn half", "[SS] CNN B/2+B/2", "T half"},
                                        {"SS tcn half", "[SS] TCN B/2+B/2", "T half"},
                                        {"SS cnn full", "[SS] CNN B+B", "T full"},
                                        {"SS tcn full", "[SS] TCN B+B", "T full"},
                                        {"standing", "Standing (floor)", "T full"}};
  return c;
}

const Column& column_keyed(const std::string& key) {
  for (const auto& c : table1_columns())
    if (c.key == key) return c;
  throw InputError("no Table I column '" + key + "'");
}

Table table1(const ReportInputs& in) {
  Table t{"table1", "Table I: normalised return", "", {"Environment"}, {}};
  t.note =
      "Mean episode return on paired episodes (every terrain given), over the return of the independent teacher of "
      "the same env named in the column's title ([T] B; [T] B/2 for the [SS] student distilled from it), as "
      "ratio: return / teacher's return. [JT] CNN's recipes: the budget ramp, alpha from 0 to 1 between the JT "
      "criterion and B / 2 (train.jt.ramp: budget); the fixed ramp, over 40 iterations after the criterion "
      "(train.jt.ramp: iterations); the return criterion, under either ramp, its criterion also waiting for the walk's "
      "return (train.jt.criterion.return_share). [JT] TCN: the recipe its agent's name gives. Standing: the standing "
      "controller (zero actions, the default pose), the "
      "return a robot earns for not moving. An agent trained with several seeds: the mean of their returns, and "
      "the lowest and highest seed's ratio. In brackets: the paper's figure (B = 600M frames there, [T] 600M = 1).";
  for (const auto& c : table1_columns())
    t.header.push_back(c.key == c.denominator ? c.title : c.title + " / " + column_keyed(c.denominator).title);
  // B is the largest teacher budget of either env: an env whose [T] B is not there yet
  // must not show its [T] B/2 as B.
  int64_t teacher_budget = 0;
  for (const json* r : of_protocol(in, Protocol::kReturn)) {
    const AgentInfo a = agent_of(*r);
    if (a.method == rl::method_name(rl::Method::kTeacher)) teacher_budget = std::max(teacher_budget, a.frames);
  }
  for (const std::string env : {"base", "failure"}) {
    std::map<std::string, std::vector<const json*>> cells;  // a cell's results, one per training seed
    for (const json* r : of_protocol(in, Protocol::kReturn)) {
      const AgentInfo a = agent_of(*r);
      if (r->at("env") != env) continue;
      if (a.method == "standing") {
        cells["standing"].push_back(r);
        continue;
      }
      if (a.trained_env != env) continue;
      const std::string method = rl::method_label(rl::parse_method(a.method));
      const bool half = method != "JT" && teacher_budget > 0 && a.frames < teacher_budget;
      std::string key = method;
      if (method != "T") key += " " + a.adaptor;
      if (method != "JT") key += half ? " half" : " full";
      // [JT] CNN has a column for each recipe (the return criterion's under whichever ramp),
      // [JT] TCN one for the recipe it has.
      if (method == "JT" && a.adaptor == "cnn") {
        if (a.jt_return_share > 0) key += " return";
        else if (fixed_ramp(a)) key += " iterations";
      }
      cells[key].push_back(r);
    }
    if (cells.empty()) continue;
    auto returns = [&](const std::string& key) {
      std::vector<double> v;
      for (const json* r : cells.at(key)) v.push_back(r->at("terrains").at("all").at("mean_return").get<double>());
      return v;
    };
    std::vector<std::string> row = {env_name(env)};
    for (const auto& c : table1_columns()) {
      const double paper = paper_table1(c.key, env);
      std::string cell = "–";
      if (cells.count(c.key) && cells.count(c.denominator)) {
        const auto nums = returns(c.key);
        const double num = mean(nums), den = mean(returns(c.denominator));
        cell = (den != 0 ? fmt(num / den, 3) : "–") + " = " + fmt(num) + " / " + fmt(den);
        if (nums.size() > 1 && den != 0) {
          const auto [lo, hi] = std::minmax_element(nums.begin(), nums.end());
          cell += "; " + std::to_string(nums.size()) + " seeds, " + fmt(*lo / den, 3) + " to " + fmt(*hi / den, 3);
        }
      } else if (cells.count(c.key)) {
        cell = "– (" + fmt(mean(returns(c.key))) + ", no " + column_keyed(c.denominator).title + ")";
      }
      row.push_back(std::isnan(paper) ? cell : cell + " (" + fmt(paper, 2) + ")");
    }
    t.rows.push_back(row);
  }
  return t;
}

Table returns_table(const ReportInputs& in) {
  Table t{"returns",
          "Returns",
          "All terrains together. Teacher's return: the mu + pi stored in the agent's own checkpoint "
          "(not Table I's denominator: for a [JT] student it is pi fed a latent it no longer trains on).",
          {"Agent", "Train seed", "Evaluated in", "Instances", "Return", "Teacher's return", "Normalised"},
          {}};
  for (const json* r : of_protocol(in, Protocol::kReturn)) {
    const json& all = r->at("terrains").at("all");
    t.rows.push_back({agent_name(*r), std::to_string(agent_of(*r).train_seed), env_name(r->at("env")),
                      num(all, "instances", 6), num(all, "mean_return"), num(all, "teacher_return"),
                      num(all, "normalized_return", 3)});
  }
  return t;
}

}  // namespace

std::map<double, BudgetPoint> budget_points(const ReportInputs& in) {
  std::map<double, BudgetPoint> points;  // M frames, to 0.1M
  for (const json* r : of_protocol(in, Protocol::kReturn, "budget")) {
    const AgentInfo a = agent_of(*r);
    if (r->at("env") != a.trained_env) continue;
    const double trained =
        a.trained_frames > 0 && a.trained_frames < a.frames ? a.trained_frames : a.frames + a.phase2_frames;
    points[std::round(trained / 1e5) / 10].returns[rl::method_label(rl::parse_method(a.method))].push_back(
        r->at("terrains").at("all").at("mean_return").get<double>());
  }
  return points;
}

namespace {

Table budget_table(const ReportInputs& in) {
  Table t{"budget",
          "[JT] against [T] as the budget grows",
          "FailureEnv runs of 4B frames (all terrains together), evaluated at checkpoints on the way (B/2, B, 2B) "
          "and at their end: the return of [JT] CNN over the return of [T] at the same frames, each the mean over "
          "its training seeds, with the lowest and highest [JT] seed's ratio; [SS] CNN 2B+2B over [T] 4B. "
          "A checkpoint on the way is not a run of that budget: its penalty curriculum and its alpha ramp run "
          "over 4B.",
          {"Frames (M)", "[T] return (seeds)", "[JT] CNN return (seeds)", "[JT] / [T]", "[SS] CNN / [T]"},
          {}};
  for (const auto& point : budget_points(in)) {
    const double frames = point.first;
    const BudgetPoint& p = point.second;  // a name the lambda can capture (clang 14: no bindings)
    auto of = [&](const std::string& m) { return p.returns.count(m) ? p.returns.at(m) : std::vector<double>{}; };
    const auto teacher = of("T"), jt = of("JT"), ss = of("SS");
    auto cell = [](const std::vector<double>& v) {
      return v.empty() ? std::string("–") : fmt(mean(v)) + " (" + std::to_string(v.size()) + ")";
    };
    const double den = teacher.empty() ? 0 : mean(teacher);
    std::string ratio = "–", ss_ratio = "–";
    if (!jt.empty() && den != 0) {
      const auto [lo, hi] = std::minmax_element(jt.begin(), jt.end());
      ratio = fmt(mean(jt) / den, 3) + (jt.size() > 1 ? "; " + fmt(*lo / den, 3) + " to " + fmt(*hi / den, 3) : "");
    }
    if (!ss.empty() && den != 0) ss_ratio = fmt(mean(ss) / den, 3);
    t.rows.push_back({fmt(frames, 3), cell(teacher), cell(jt), ratio, ss_ratio});
  }
  return t;
}

std::string with_paper(const std::string& ours, double paper) {
  return std::isnan(paper) ? ours : ours + " (" + fmt(paper) + ")";
}

// Result files of one agent trained with different seeds, evaluated alike (paired).
struct SeedGroup {
  std::string agent, setup;  // agent_name; the evaluation's settings (same setup: same episodes)
  std::vector<const json*> results;
};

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

double finite_mean(const std::vector<double>& v) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  return mean(f);
}

// A robot that fell by its failure has no step after it: its velocity_after is null.
bool up_at_failure(const json& robots, size_t i) { return robots.at("velocity_after").at(i).is_number(); }

// Which robots a per-robot figure is taken over.
enum class Robots { kAll, kUpAtFailure };

// The per-robot values of `key` in every result of a group, robots [begin, begin + count);
// NaN (left out of finite_mean) where there is none or the robot is not among `robots`.
std::optional<std::vector<std::vector<double>>> robots_of(const SeedGroup& g, const std::string& key, size_t begin,
                                                          size_t count, Robots robots = Robots::kAll) {
  std::vector<std::vector<double>> values;
  for (const json* r : g.results) {
    const json& all = r->at("terrains").at("all");
    if (!all.contains("per_robot") || !all.at("per_robot").contains(key) ||
        all.at("per_robot").at(key).size() < begin + count)
      return std::nullopt;
    const json& per_robot = all.at("per_robot");
    std::vector<double> v;
    for (size_t i = begin; i < begin + count; ++i) {
      const json& x = per_robot.at(key).at(i);
      const bool among = robots == Robots::kAll || up_at_failure(per_robot, i);
      v.push_back(x.is_number() && among ? x.get<double>() : NAN);  // null: no alive step after the failure
    }
    values.push_back(v);
  }
  return values;
}

constexpr int kReplicates = 1000;
constexpr uint64_t kBootstrapSeed = 20261215;  // fixed: the same inputs give the same report

std::string interval(const Estimate& e) { return fmt(e.mean) + " [" + fmt(e.lo) + ", " + fmt(e.hi) + "]"; }

// "mean [lo, hi]" over the group's seeds for one terrain row (robots [begin, begin + count)
// of "all"); the mean of the row's figure alone where a file has no per-robot values.
std::string estimate(const SeedGroup& g, const std::string& terrain, const std::string& robot_key, const char* row_key,
                     const Statistic& statistic, size_t begin, size_t count, Robots robots = Robots::kAll) {
  if (const auto values = robots_of(g, robot_key, begin, count, robots); values && count > 0)
    return interval(paired_bootstrap(*values, statistic, kReplicates, kBootstrapSeed));
  if (robots != Robots::kAll) return "–";  // a row's figure is over all robots
  std::vector<double> v;
  for (const json* r : g.results)
    if (r->at("terrains").contains(terrain) && r->at("terrains").at(terrain).contains(row_key))
      v.push_back(r->at("terrains").at(terrain).at(row_key).get<double>());
  return v.empty() ? "–" : fmt(mean(v));
}

// The mean over a group's files of a row's figure.
std::string group_mean(const SeedGroup& g, const std::function<const json&(const json&)>& row, const char* key,
                       int digits = 3) {
  std::vector<double> v;
  for (const json* r : g.results)
    if (row(*r).contains(key) && row(*r)[key].is_number()) v.push_back(row(*r)[key].get<double>());
  return v.empty() ? "–" : fmt(mean(v), digits);
}

// A row of Table II: a terrain, or "all", and its robots [begin, begin + count) of "all"'s
// per-robot lists (terrains in terrain_types order, `instances` robots each).
struct TerrainRows {
  std::string terrain;
  size_t begin, count;
};

std::vector<TerrainRows> terrain_rows(const json& result) {
  std::vector<std::string> terrains = result.value("terrain_types", std::vector<std::string>{});
  if (terrains.empty())  // an older file: its rows without per-robot figures
    for (const auto& [name, row] : result.at("terrains").items())
      if (name != "all") terrains.push_back(name);
  const size_t n = static_cast<size_t>(result.value("instances", 0));
  std::vector<TerrainRows> rows;
  for (size_t c = 0; c < terrains.size(); ++c)
    if (result.at("terrains").contains(terrains[c])) rows.push_back({terrains[c], c * n, n});
  if (result.at("terrains").contains("all")) rows.push_back({"all", 0, terrains.size() * n});
  return rows;
}

const Statistic kP25 = [](const std::vector<double>& v) { return percentile(v, 25); };
const Statistic kP50 = [](const std::vector<double>& v) { return percentile(v, 50); };

// Each seed's mean of a per-robot figure over robots [begin, begin + count).
std::optional<std::vector<double>> seed_means(const SeedGroup& g, const std::string& key, size_t begin, size_t count) {
  const auto values = robots_of(g, key, begin, count);
  if (!values) return std::nullopt;
  std::vector<double> means;
  for (const auto& v : *values) means.push_back(finite_mean(v));
  return means;
}

// "mean [lo, hi]" with the seed as the unit; "–" with fewer than two seeds.
std::string over_seeds(const SeedGroup& g, const std::string& key, size_t begin, size_t count) {
  const auto means = seed_means(g, key, begin, count);
  return means && means->size() > 1 ? interval(seed_interval(*means)) : "–";
}

Table table2(const ReportInputs& in) {
  Table t{"table2",
          "Table II: one joint locked at a random time",
          "Walking survival (the headline): the clock runs from the failure until a fall or a stall (forward velocity "
          "over a trailing window below a threshold; both in the result files), as % of the window S; a robot that "
          "fell by its failure counts 0 (Fell before failure: how many, of Instances); up at failure: the mean over "
          "the robots with a step after their failure alone. Survival: the clock stops at a fall only. Velocities in "
          "m/s, distance after in m. Mean over the training seeds given "
          "(Seeds) with a 95 % confidence interval in square brackets (paired bootstrap over seeds and instances, "
          "1000 replicates, fixed seed); seed as unit: each seed's mean over its instances, with Student's t interval "
          "over the seeds (the wider, as the seeds differ more than the instances' draws). Left the lane: robots up "
          "when their window ended off the lane they failed on (mean over seeds). In round brackets: the paper's "
          "figure for an agent of the same training env.",
          {"Agent", "Seeds", "Terrain", "Instances", "Velocity before", "Velocity after", "Walking avg %",
           "Walking avg %, up at failure", "Walking P25 %", "Walking P50 %", "Distance after", "Still walking",
           "Survival avg %", "P25 %", "P50 %", "Fell before failure", "Walking avg %, seed as unit",
           "Distance after, seed as unit", "Left the lane"},
          {}};
  for (const SeedGroup& g : seed_groups(in, Protocol::kSurvival)) {
    const json& first = *g.results.front();
    for (const TerrainRows& rows : terrain_rows(first)) {
      const std::string& terrain = rows.terrain;  // a plain name: a lambda below captures it
      const size_t begin = rows.begin, count = rows.count;
      // The paper's figures beside trained agents only, not beside the standing controller.
      const auto paper =
          agent_of(first).method == "standing" ? std::nullopt : paper_table2(agent_of(first).trained_env, terrain);
      auto row = [&](const json& r) -> const json& { return r.at("terrains").at(terrain); };
      std::vector<std::string> cells = {g.agent, std::to_string(g.results.size()), terrain,
                                        group_mean(g, row, "instances", 6)};
      cells.push_back(paper ? with_paper(group_mean(g, row, "velocity_before"), (*paper)[0])
                            : group_mean(g, row, "velocity_before"));
      const std::string after = estimate(g, terrain, "velocity_after", "velocity_after", finite_mean, begin, count);
      cells.push_back(paper ? with_paper(after, (*paper)[1]) : after);
      cells.push_back(estimate(g, terrain, "walking", "walking_avg", finite_mean, begin, count));
      cells.push_back(estimate(g, terrain, "walking", "walking_avg", finite_mean, begin, count, Robots::kUpAtFailure));
      cells.push_back(estimate(g, terrain, "walking", "walking_p25", kP25, begin, count));
      cells.push_back(estimate(g, terrain, "walking", "walking_p50", kP50, begin, count));
      cells.push_back(estimate(g, terrain, "distance_after_m", "distance_after_m", finite_mean, begin, count));
      cells.push_back(group_mean(g, row, "still_walking_fraction"));
      const char* keys[] = {"survival_avg", "survival_p25", "survival_p50"};
      for (int k = 0; k < 3; ++k)
        cells.push_back(paper ? with_paper(group_mean(g, row, keys[k]), (*paper)[2 + k]) : group_mean(g, row, keys[k]));
      cells.push_back(group_mean(g, row, "fell_before_failure", 6));
      for (const char* key : {"walking", "distance_after_m"}) cells.push_back(over_seeds(g, key, begin, count));
      cells.push_back(group_mean(g, row, "left_tile", 6));
      t.rows.push_back(cells);
    }
  }
  return t;
}

// The paper's claim behind Table II, tested directly: the FailureEnv agent against the
// BaseEnv agent of the same method, met with the same episodes.
Table table2_difference(const ReportInputs& in) {
  Table t{
      "table2_difference",
      "Table II: FailureEnv's agent against BaseEnv's",
      "The same method trained in each env, evaluated on the same episodes: FailureEnv's figure minus BaseEnv's, "
      "each the mean over its training seeds, with a 95 % confidence interval (paired bootstrap: the same "
      "instances drawn for both agents, each agent's seeds drawn with replacement; 1000 replicates, fixed seed). "
      "Welch over seeds: the seed as the unit (each seed's mean over the instances), Welch's t interval. "
      "Above 0: FailureEnv's agent is ahead, as the paper claims; an interval that holds 0 does not tell them apart.",
      {"Agent", "Seeds (FailureEnv, BaseEnv)", "Terrain", "Velocity after", "Walking avg %",
       "Walking avg %, up at failure", "Distance after", "Survival avg %", "Walking avg %, Welch over seeds",
       "Distance after, Welch over seeds"},
      {}};
  const auto groups = seed_groups(in, Protocol::kSurvival);
  for (const SeedGroup& f : groups) {
    if (agent_of(*f.results.front()).trained_env != "failure") continue;
    const std::string recipe = recipe_name(*f.results.front());
    for (const SeedGroup& b : groups) {
      if (b.setup != f.setup || agent_of(*b.results.front()).trained_env != "base" ||
          recipe_name(*b.results.front()) != recipe)
        continue;
      for (const auto& [terrain, begin, count] : terrain_rows(*f.results.front())) {
        std::vector<std::string> cells = {
            recipe, std::to_string(f.results.size()) + ", " + std::to_string(b.results.size()), terrain};
        const std::pair<const char*, Robots> figures[] = {{"velocity_after", Robots::kAll},
                                                          {"walking", Robots::kAll},
                                                          {"walking", Robots::kUpAtFailure},
                                                          {"distance_after_m", Robots::kAll},
                                                          {"survival", Robots::kAll}};
        for (const auto& [key, robots] : figures) {
          const auto fv = robots_of(f, key, begin, count, robots), bv = robots_of(b, key, begin, count, robots);
          cells.push_back(fv && bv && count > 0
                              ? interval(paired_difference(*fv, *bv, finite_mean, kReplicates, kBootstrapSeed))
                              : "–");
        }
        for (const char* key : {"walking", "distance_after_m"}) {
          const auto fm = seed_means(f, key, begin, count), bm = seed_means(b, key, begin, count);
          cells.push_back(fm && bm && fm->size() > 1 && bm->size() > 1 ? interval(welch_difference(*fm, *bm)) : "–");
        }
        t.rows.push_back(cells);
      }
    }
  }
  return t;
}

// Robots by the terrain level they were on at their failure (all terrains together).
Table level_table(const ReportInputs& in) {
  Table t{"levels",
          "Table II by terrain level",
          "Each robot is judged on the tile it stands on at its failure (its level here); a robot that walks off it "
          "standing counts as walking to S. Fell by the failure: no step after it, so no level and walking and "
          "survival 0; off the tiles: up at the failure, but beyond the terrain's tiles. Ended elsewhere: the share "
          "whose last step was on "
          "another level.",
          {"Agent", "Level at failure", "Instances", "Walking avg %", "Survival avg %", "Distance after",
           "Ended elsewhere"},
          {}};
  for (const SeedGroup& g : seed_groups(in, Protocol::kSurvival))
    for (const json* r : g.results) {
      const json& all = r->at("terrains").at("all");
      if (!all.contains("per_robot")) continue;
      const json& robots = all.at("per_robot");
      constexpr int kFellByFailure = -2;  // below the env's -1, off the tiles
      std::map<int, std::vector<size_t>> by_level;
      for (size_t i = 0; i < robots.at("level_at_failure").size(); ++i)
        by_level[up_at_failure(robots, i) ? robots.at("level_at_failure").at(i).get<int>() : kFellByFailure].push_back(
            i);
      for (const auto& [level, members] : by_level) {
        std::vector<double> walking, survival, distance;
        int elsewhere = 0;
        for (size_t i : members) {
          walking.push_back(robots.at("walking").at(i).get<double>());
          survival.push_back(robots.at("survival").at(i).get<double>());
          distance.push_back(robots.at("distance_after_m").at(i).get<double>());
          elsewhere += robots.at("level_at_end").at(i).get<int>() != level;
        }
        const std::string name =
            agent_name(*r) + (g.results.size() > 1 ? ", train seed " + std::to_string(agent_of(*r).train_seed) : "");
        t.rows.push_back({name,
                          level == kFellByFailure ? "fell by the failure"
                          : level < 0             ? "off the tiles"
                                                  : std::to_string(level),
                          std::to_string(members.size()), fmt(mean(walking)), fmt(mean(survival)), fmt(mean(distance)),
                          level == kFellByFailure ? "–" : fmt(elsewhere / static_cast<double>(members.size()), 2)});
      }
    }
  return t;
}

Table multi_table(const ReportInputs& in) {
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

Table lock_table(const ReportInputs& in) {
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
Table tracking_table(const ReportInputs& in) {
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

}  // namespace

std::vector<Table> report_tables(const ReportInputs& in) {
  std::vector<Table> tables = {table1(in),      returns_table(in), table2(in),    table2_difference(in),
                               level_table(in), multi_table(in),   lock_table(in)};
  if (!of_protocol(in, Protocol::kReturn, "budget").empty()) tables.insert(tables.begin() + 1, budget_table(in));
  if (!of_protocol(in, Protocol::kTracking).empty()) tables.push_back(tracking_table(in));
  return tables;
}

}  // namespace ftquad::eval
