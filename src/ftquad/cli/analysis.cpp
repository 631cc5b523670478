// `ftquad gait`, `ftquad report` and `ftquad reproduce`: the paper's figures and tables.
#include <filesystem>
#include <iostream>
#include <memory>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/eval/gait.h"
#include "ftquad/eval/protocols.h"
#include "ftquad/eval/report.h"
#include "ftquad/eval/report_charts.h"
#include "ftquad/eval/reproduce.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad::cli {
namespace {

struct GaitOptions {
  std::string checkpoint, lock, terrain = "flat", out, label;
  double seconds = 0;
  unsigned long seed = 1;
};

void gait(const GaitOptions& o) {
  const eval::EvaluatedAgent policy = eval::load_agent(o.checkpoint);
  const EnvSpec spec = EnvSpec::from_config(policy.config);
  const FailureEvent lock = parse_failure_event("--lock", o.lock, FailureKind::kLock, spec.robot);
  const double seconds = o.seconds > 0 ? o.seconds : lock.time + 4;
  if (lock.time >= seconds) throw InputError("--lock at " + std::to_string(lock.time) + " s is past --seconds");
  const eval::GaitTrace trace = eval::record_gait(policy, policy.config, lock, seconds, o.seed, o.terrain);
  const std::string title = (o.label.empty() ? eval::default_label(policy) : o.label) + ", " + o.terrain;
  write_file_atomic(o.out, eval::gait_svg(trace, title));
  std::cout << "gait of " << title << ": " << trace.contacts.size() << " steps"
            << (trace.fall_time >= 0 ? ", fell at " + std::to_string(trace.fall_time) + " s" : ", still up") << "; "
            << o.out << "\n";
}

struct ReportOptions {
  std::vector<std::string> inputs;
  std::string out, charts, title = "ftquad results", note;
};

// Every chart drawn before the first is written: an input that cannot be read leaves none.
void write_charts(const eval::ReportInputs& in, const std::string& dir) {
  std::vector<eval::Chart> charts;
  try {
    charts = eval::report_charts(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("--charts: the inputs cannot be read together: ") + e.what());
  }
  if (charts.empty()) throw InputError("--charts: none of the inputs has a figure the charts draw");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) throw InputError("--charts: cannot make folder '" + dir + "'");
  std::cout << "charts:";
  for (const eval::Chart& c : charts) {
    write_file_atomic((std::filesystem::path(dir) / c.file).string(), c.svg);
    std::cout << " " << (std::filesystem::path(dir) / c.file).string();
  }
  std::cout << "\n";
}

void report(const ReportOptions& o) {
  if (o.out.empty() && o.charts.empty()) throw InputError("report: give --out FILE.html, --charts FOLDER or both");
  const eval::ReportInputs in = eval::read_report_inputs(o.inputs);
  if (!o.charts.empty()) write_charts(in, o.charts);
  if (o.out.empty()) return;
  const std::string md_path = o.out.size() > 5 && o.out.substr(o.out.size() - 5) == ".html"
                                  ? o.out.substr(0, o.out.size() - 5) + ".md"
                                  : o.out + ".md";
  const eval::Report r = eval::make_report(in, o.title, o.note);
  write_file_atomic(o.out, r.html);
  write_file_atomic(md_path, r.markdown);
  std::cout << "report: " << o.out << " and " << md_path << "\n";
}

}  // namespace

void add_gait(CLI::App& app) {
  auto o = std::make_shared<GaitOptions>();
  CLI::App* cmd =
      app.add_subcommand("gait", "draw the feet's contact timeline around a joint lock (the paper's Fig. 3) as SVG");
  cmd->add_option("--checkpoint", o->checkpoint, "training checkpoint or policy.pt")->required();
  cmd->add_option("--lock", o->lock, "JOINT@TIME[:TOL]: the joint that locks, when, its tolerance (rad)")->required();
  cmd->add_option("--seconds", o->seconds, "length of the recording, s (default: lock time + 4)");
  cmd->add_option("--terrain", o->terrain, "terrain type (easiest level)")->check(CLI::IsMember(tile_type_names()));
  cmd->add_option("--seed", o->seed, "random seed");
  cmd->add_option("--label", o->label, "the agent's name in the title");
  cmd->add_option("--out", o->out, "output SVG file")->required();
  cmd->callback([o] { gait(*o); });
}

void add_report(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd =
      app.add_subcommand("report", "the paper's tables and figures from results, run folders and gait diagrams");
  cmd->add_option("inputs", o->inputs,
                  "protocol results (.json), gait diagrams (.svg), run folders, or folders of these")
      ->required();
  cmd->add_option("--out", o->out, "output HTML file (the Markdown tables go beside it, .md)");
  cmd->add_option("--charts", o->charts,
                  "folder for the reading's charts as SVG files: table1.svg, table2_walking.svg, budget.svg");
  cmd->add_option("--title", o->title, "the report's title");
  cmd->add_option("--note", o->note, "paragraphs (Markdown) opening the report: how the results were made");
  cmd->callback([o] { report(*o); });
}

void add_reproduce(CLI::App& app) {
  auto o = std::make_shared<eval::ReproduceOptions>();
  CLI::App* cmd =
      app.add_subcommand("reproduce", "train, evaluate and report every variant the paper compares (resumable)");
  cmd->add_option("--scale", o->scale,
                  "tiny (minutes) | small (B = 4M: about a day on 2 cores, resumable; it prints its ETA) | paper (the "
                  "paper's budgets)")
      ->check(CLI::IsMember({"tiny", "small", "paper"}));
  cmd->add_option("--out", o->out, "folder of the reproduction (runs, results, report)")->required();
  cmd->add_option("--threads", o->threads, "threads (0: every core)");
  cmd->add_option("--seed", o->seed, "seed of training and of the paired evaluation");
  auto seeds = std::make_shared<std::string>("1,2,3");
  cmd->add_option("--seeds", *seeds, "training seeds of the two Table II agents, comma-separated (besides --seed)")
      ->capture_default_str();
  cmd->callback([o, seeds] {
    o->seeds = eval::parse_seeds(*seeds);
    StopOnSignal stop;
    if (!eval::reproduce(*o, stop.flag())) {
      std::cout << "stopped; finished stages are kept. Continue with the same command.\n";
      throw CLI::RuntimeError(130);
    }
  });
}

}  // namespace ftquad::cli
