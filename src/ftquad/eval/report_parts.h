#pragma once
// What the report's three parts share: report_inputs.cpp reads the files, report_tables.*
// makes the tables from them (one source per table group: report_table1-3.cpp),
// report_page.cpp draws the figures and writes the page.
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

#include "ftquad/eval/protocol_kind.h"
#include "ftquad/eval/report.h"

namespace ftquad::eval {

struct Table {
  std::string id, title, note;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// Every table, in the page's order.
std::vector<Table> report_tables(const ReportInputs& in);

// The results of a protocol in a study: "" for the paper's tables, "budget" for the series
// against B (which Table I must not take for its [T] B).
std::vector<const nlohmann::json*> of_protocol(const ReportInputs& in, Protocol protocol,
                                               const std::string& study = "");

// "label[, fixed ramp][, return criterion] (Env)".
std::string agent_name(const nlohmann::json& result);

// [JT] against [T] as B grows: the "budget" study's returns (eval/reproduce.h), by the
// frames each checkpoint had trained ([SS]: both phases; M, to 0.1M).
struct BudgetPoint {
  std::map<std::string, std::vector<double>> returns;  // "T", "JT", "SS": one per seed
};
std::map<double, BudgetPoint> budget_points(const ReportInputs& in);

// The page from the inputs; json::exception where a field cannot be read (make_report and
// the reader of one result turn it into an InputError of their own).
Report render_report(const ReportInputs& in, const std::string& title, const std::string& preface);

// The metrics the training curves draw (curve_lines keeps these).
struct Curve {
  std::string key, title, y_label;
  size_t window;  // trailing mean over this many iterations (1: as logged)
};
const std::vector<Curve>& curve_metrics();

}  // namespace ftquad::eval
