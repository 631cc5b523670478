#pragma once
// `ftquad report`: the paper's tables and figures from protocol results, training runs and
// gait diagrams, as one self-contained HTML page (inline SVG, no scripts, nothing fetched)
// and the same tables as Markdown.
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace ftquad::eval {

struct RunCurves {
  std::string name;
  std::vector<nlohmann::json> lines;  // metrics.jsonl
};

struct ReportInputs {
  std::vector<nlohmann::json> results;                     // protocol result files
  std::vector<std::pair<std::string, std::string>> gaits;  // (name, SVG)
  std::vector<RunCurves> runs;
};

// Each path: a protocol result (.json), a gait diagram (.svg), a run folder (holding
// metrics.jsonl), a run's curves (<run>.jsonl: metrics lines, e.g. slimmed by
// curve_lines) or a folder of such files and folders. Throws InputError naming the path.
ReportInputs read_report_inputs(const std::vector<std::string>& paths);

// metrics.jsonl's text cut to what the report's training curves draw (a fraction of its
// size, for keeping a run's curves without its folder).
std::string curve_lines(const std::string& metrics_jsonl);

struct Report {
  std::string html, markdown;
};
// `preface` (Markdown paragraphs, e.g. how the results were made) opens both.
Report make_report(const ReportInputs& in, const std::string& title, const std::string& preface);

}  // namespace ftquad::eval
