#include "ftquad/eval/reproduce.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "ftquad/common/config.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/common/thread_pool.h"
#include "ftquad/eval/gait.h"
#include "ftquad/eval/protocols.h"
#include "ftquad/eval/report.h"
#include "ftquad/eval/svg.h"
#include "ftquad/rl/trainer.h"

namespace ftquad::eval {

namespace fs = std::filesystem;

const Scale& scale_named(const std::string& name) {
  // tiny: the plumbing in minutes. small: B sized so that the whole reproduction fits about
  // 8 hours on a 2-core machine (docs/evaluation.md: [JT] TCN and [SS] TCN set the pace), on the paper's
  // terrains with the level curriculum. paper: the paper's budgets and networks.
  static const std::vector<Scale> scales = {
      {"tiny", 2048, "train",
       {"train.envs=16", "ppo.steps_per_env=8", "train.eval.every=0", "train.checkpoint_every=8",
        "env.episode_length_s=4", "failure.time=[0.5, 1.0]", "train.progress=off"},
       2, 2},
      {"small", 4e6, "train", {"terrain.types=[smooth_slope, rough_slope, discrete]", "train.curriculum.enabled=true"}, 200, 20},
      {"paper", 6e8, "train/paper", {}, 1500, 20}};
  for (const auto& s : scales)
    if (s.name == name) return s;
  throw InputError("unknown scale '" + name + "' (tiny, small, paper)");
}

std::vector<unsigned long> parse_seeds(const std::string& text) {
  std::vector<unsigned long> seeds;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    try {
      if (!item.empty() && item[0] != '-') seeds.push_back(std::stoul(item, &used));
    } catch (const std::logic_error&) {
    }
    if (item.empty() || used != item.size()) throw InputError("--seeds: '" + item + "' in '" + text + "' is not a seed");
  }
  if (seeds.empty()) throw InputError("--seeds must name at least one training seed, got an empty list");
  return seeds;
}

namespace {

using Clock = std::chrono::steady_clock;

struct Stage {
  std::string what;
  std::vector<std::string> outputs;  // under --out; all there: the stage is done
  double cost;                       // relative work, for the ETA
  std::function<bool()> run;         // false: stopped before the end
};

// Frames of one method relative to a teacher's frame, for the ETA: the small reproduction's
// own fps for the CNN students (its [SS] phase 2 is about as fast as a teacher), and bench
// learn's TCN / CNN ratio (1.65) for the TCN ones.
double frame_cost(rl::Method method, rl::AdaptorKind adaptor) {
  if (method == rl::Method::kTeacher) return 1;
  const double cnn = method == rl::Method::kJointTraining ? 1.45 : 1.05;
  return adaptor == rl::AdaptorKind::kTcn ? 1.65 * cnn : cnn;
}

std::string hours(double s) {
  char buf[32];
  if (s < 60) return fmt(s, 2) + " s";
  std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(std::fmod(s, 3600) / 60));
  return buf;
}

std::string machine() {
  std::string cpu = "unknown CPU";
  try {
    const std::string info = read_file("/proc/cpuinfo");
    const auto at = info.find("model name");
    if (at != std::string::npos) cpu = info.substr(info.find(':', at) + 2, info.find('\n', at) - info.find(':', at) - 2);
  } catch (const InputError&) {
  }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
}

class Reproduction {
 public:
  Reproduction(const ReproduceOptions& o, const std::atomic<bool>& stop)
      : o_(o), scale_(scale_named(o.scale)), out_(o.out), stop_(stop), threads_(resolve_threads(o.threads)) {
    if (o.out.empty()) throw InputError("--out is required: the folder of the reproduction");
    for (const char* d : {"runs", "results", "gait", "curves", "teachers", "students"}) fs::create_directories(out_ / d);
    // Cheapest and most telling first, so a stopped reproduction has the main tables:
    // Table I's [JT] and [SS] CNN before the extra seeds of Table II's intervals.
    const std::vector<std::string> envs = {"failure", "base"};
    for (const auto& env : envs) add_teacher(env);
    for (const auto& env : envs) add_standing(env);
    for (const auto& env : envs) add_student(env, rl::Method::kJointTraining, rl::AdaptorKind::kCnn, false);
    for (const auto& env : envs)
      for (bool half : {true, false}) add_student(env, rl::Method::kSeparateSupervised, rl::AdaptorKind::kCnn, half);
    // More training seeds: the Table II agents' ([JT] CNN), then [T] B's, Table I's
    // denominator (one seed's teacher is known to no better than 15 %).
    for (const rl::Method m : {rl::Method::kJointTraining, rl::Method::kTeacher})
      for (const auto& env : envs)
        for (unsigned long seed : o.seeds)
          if (seed != o.seed) add_seed(env, m, seed);
    // Table I's [JT] under the fixed ramp too (issue: the budget ramp may flatter [JT]).
    for (const auto& env : envs) add_student(env, rl::Method::kJointTraining, rl::AdaptorKind::kCnn, false, "iterations");
    for (const auto& env : envs) add_student(env, rl::Method::kJointTraining, rl::AdaptorKind::kTcn, false);
    for (const auto& env : envs)
      for (bool half : {true, false}) add_student(env, rl::Method::kSeparateSupervised, rl::AdaptorKind::kTcn, half);
    stages_.push_back({"write report.html and report.md", {}, 0, [this] { return write_report(); }});
  }

  bool run() {
    double cost_done = 0, seconds_done = 0, cost_left = 0;
    for (const auto& s : stages_)
      if (!done(s)) cost_left += s.cost;
    for (size_t k = 0; k < stages_.size(); ++k) {
      const Stage& s = stages_[k];
      if (done(s)) continue;
      std::cout << "[reproduce " << k + 1 << "/" << stages_.size() << "] " << s.what;
      if (seconds_done > 0) std::cout << " (ETA of the whole reproduction: " << hours(cost_left * seconds_done / cost_done) << ")";
      std::cout << std::endl;
      const auto start = Clock::now();
      if (!s.run()) return false;
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      cost_done += s.cost, seconds_done += seconds, cost_left -= s.cost;
      std::cout << "  done in " << hours(seconds) << std::endl;
    }
    std::cout << "report: " << (out_ / "report.html").string() << " and " << (out_ / "report.md").string() << "\n";
    return true;
  }

 private:
  bool done(const Stage& s) const {
    if (s.outputs.empty()) return false;
    for (const auto& o : s.outputs)
      if (!fs::exists(out_ / o)) return false;
    return true;
  }
  fs::path run_dir(const std::string& agent) const { return out_ / "runs" / agent; }

  Config config(const std::string& preset) const {
    Config cfg = Config::load(Config::config_dir() + "/" + scale_.presets + "/" + preset + ".yaml");
    for (const auto& s : scale_.sets) cfg.set(s);
    cfg.set("train.threads", YAML::Node(o_.threads));
    cfg.set("train.seed", YAML::Node(static_cast<long>(o_.seed)));
    return cfg;
  }

  bool train(const Config& cfg, const fs::path& dir) {
    rl::Trainer trainer(cfg, dir.string(), !rl::Trainer::newest_checkpoint(dir.string()).empty());
    trainer.run(stop_);
    return trainer.finished();
  }

  // `prepare` runs when the stage starts, on a copy of `cfg` (for what exists only then).
  // A finished run leaves its curves (curves/<agent>.jsonl) and its final checkpoint
  // (teachers/<agent>.pt or students/<agent>.pt, what a pending evaluation loads): with
  // results/ and gait/ they are all the report and the later stages read, so the run folders
  // may go once they are there. The checkpoint is one of the stage's outputs only for the
  // teachers [SS] distils (add_teacher): folders from before the others were kept need not
  // train again.
  void add_train(const std::string& agent, const Config& cfg, double frames, std::function<void(Config&)> prepare = {}) {
    const double cost = frames * frame_cost(rl::method_of(cfg), rl::parse_adaptor(cfg.str("networks.adaptor.kind")));
    const double total = static_cast<double>(rl::TrainSpec::from_config(cfg).total_frames());
    const bool teacher = rl::method_of(cfg) == rl::Method::kTeacher;
    const fs::path kept = out_ / (teacher ? teacher_checkpoint(agent) : "students/" + agent + ".pt");
    kept_[agent] = kept;
    stages_.push_back({"train " + agent + " (to " + fmt(total / 1e6) + "M frames)", {curves(agent)}, cost,
                       [this, agent, cfg, prepare, kept] {
                         Config c = cfg;
                         if (prepare) prepare(c);
                         if (!train(c, run_dir(agent))) return false;
                         fs::copy_file(rl::Trainer::newest_checkpoint(run_dir(agent).string()), kept,
                                       fs::copy_options::overwrite_existing);
                         write_file_atomic((out_ / curves(agent)).string(),
                                           curve_lines(read_file((run_dir(agent) / "metrics.jsonl").string())));
                         return true;
                       }});
  }
  static std::string curves(const std::string& agent) { return "curves/" + agent + ".jsonl"; }
  static std::string teacher_checkpoint(const std::string& agent) { return "teachers/" + agent + ".pt"; }
  // What an agent's evaluations load: its run folder's newest checkpoint, or the kept one
  // when the run folder is gone.
  std::string final_checkpoint(const std::string& agent) const {
    if (fs::exists(run_dir(agent))) return rl::Trainer::newest_checkpoint(run_dir(agent).string());
    const fs::path& kept = kept_.at(agent);
    if (!fs::exists(kept))
      throw InputError(agent + " is trained (" + curves(agent) + ") but neither its run folder " + run_dir(agent).string() +
                       " nor its kept checkpoint " + kept.string() + " is there: delete " + (out_ / curves(agent)).string() +
                       " to train it again");
    return kept.string();
  }

  // [T] B/2 and [T] B are separate runs: each grows its penalty curriculum over its own
  // budget, as the [JT] and [SS] runs it is compared with do. ([T] B trained on from [T] B/2
  // would get its penalties whole at B/4, where a [JT] B run gets them at B/2.)
  void add_teacher(const std::string& env) {
    for (const bool half : {true, false}) {
      const std::string agent = env + (half ? "_teacher_half" : "_teacher");
      const long b = static_cast<long>(half ? scale_.budget / 2 : scale_.budget);
      Config cfg = config(env + "_teacher");
      cfg.set("train.frames", YAML::Node(b));
      add_train(agent, cfg, b);
      stages_.back().outputs.push_back(teacher_checkpoint(agent));  // what [SS] distils
      add_evals(agent, false);
    }
  }

  // The standing controller in the env's teacher preset: Table I's floor.
  void add_standing(const std::string& env) {
    const Config cfg = config(env + "_teacher");
    add_protocol_run("standing_" + env + ".return", Protocol::kReturn, [env](ProtocolOptions& p) { p.env = env; },
                     [cfg] { return std::pair{rl::standing_policy(cfg), std::string()}; });
  }

  // One more training seed of [T] B (Table I's denominator) or of a Table II agent ([JT]
  // CNN), evaluated for the mean over seeds of its Table I cell, and [JT] CNN for Table II.
  void add_seed(const std::string& env, rl::Method m, unsigned long seed) {
    const bool teacher = m == rl::Method::kTeacher;
    const std::string preset = env + (teacher ? "_teacher" : "_jt_cnn");
    const std::string agent = preset + "_seed" + std::to_string(seed);
    Config cfg = config(preset);
    cfg.set("train.seed", YAML::Node(static_cast<long>(seed)));
    cfg.set("train.frames", YAML::Node(static_cast<long>(scale_.budget)));
    add_train(agent, cfg, scale_.budget);
    if (!teacher) add_protocol(agent, Protocol::kSurvival, [](ProtocolOptions&) {});
    add_protocol(agent, Protocol::kReturn, [env](ProtocolOptions& p) { p.env = env; });
  }

  // `ramp`: train.jt.ramp when not the preset's (agent <name>_ramp_<ramp>, return only).
  void add_student(const std::string& env, rl::Method m, rl::AdaptorKind kind, bool half, const std::string& ramp = "") {
    const std::string method = rl::method_name(m), adaptor = rl::adaptor_name(kind);
    const std::string agent = env + "_" + method + "_" + adaptor + (half ? "_half" : "") + (ramp.empty() ? "" : "_ramp_" + ramp);
    Config cfg = config(env + "_" + method + "_" + adaptor);
    if (!ramp.empty()) cfg.set("train.jt.ramp", YAML::Node(ramp));
    const long b = static_cast<long>(half ? scale_.budget / 2 : scale_.budget);
    if (m == rl::Method::kJointTraining) {
      cfg.set("train.frames", YAML::Node(b));
      add_train(agent, cfg, b);
    } else {  // phase 1 is the [T] run of the same budget
      cfg.set("train.ss.phase1_frames", YAML::Node(b));
      cfg.set("train.ss.phase2_frames", YAML::Node(b));
      const fs::path teacher = out_ / teacher_checkpoint(env + (half ? "_teacher_half" : "_teacher"));
      add_train(agent, cfg, b, [teacher](Config& c) { c.set("train.ss.teacher", YAML::Node(teacher.string())); });
    }
    add_evals(agent, m == rl::Method::kJointTraining && kind == rl::AdaptorKind::kCnn && !half && ramp.empty());
  }

  // Return protocol for every agent; the full set of protocols and gait diagrams for the
  // paper's deployed students ([JT] CNN).
  void add_evals(const std::string& agent, bool all) {
    const std::string env = agent.rfind("failure", 0) == 0 ? "failure" : "base";
    add_protocol(agent, Protocol::kReturn, [env](ProtocolOptions& p) { p.env = env; });
    if (!all) return;
    add_protocol(agent, Protocol::kSurvival, [](ProtocolOptions&) {});
    add_protocol(agent, Protocol::kLockModes, [](ProtocolOptions&) {});
    for (const auto& [k, placement] : {std::pair{2, "across_legs"}, std::pair{3, "same_leg"}, std::pair{3, "across_legs"}})
      add_protocol(agent, Protocol::kMulti, [k = k, placement = std::string(placement)](ProtocolOptions& p) {
        p.joints = k;
        p.placement = placement;
      }, "_" + std::to_string(k) + "_" + placement);
    for (const char* lock : {"FR_thigh", "RL_calf"}) add_gait(agent, lock);
  }

  void add_protocol(const std::string& agent, Protocol protocol, std::function<void(ProtocolOptions&)> tune,
                    const std::string& suffix = "") {
    add_protocol_run(agent + "." + protocol_name(protocol) + suffix, protocol, tune, [this, agent] {
      const std::string checkpoint = final_checkpoint(agent);
      return std::pair{rl::load_policy(checkpoint), checkpoint};
    });
  }

  // `load` gives the policy and its checkpoint's path when the stage runs.
  void add_protocol_run(const std::string& name, Protocol protocol, std::function<void(ProtocolOptions&)> tune,
                        std::function<std::pair<rl::LoadedPolicy, std::string>()> load) {
    // Robot-steps of the protocol (three terrains, ~1000 steps a robot; return runs the
    // teacher too, lock_modes six rows on one terrain), an env step costing ~half a frame.
    const double cost = scale_.instances * 3.0 * (protocol == Protocol::kLockModes || protocol == Protocol::kReturn ? 2 : 1) * 1000 * 0.5;
    stages_.push_back({"evaluate " + name, {"results/" + name + ".json"}, cost, [this, protocol, tune, load, name] {
                         ProtocolOptions p;
                         p.protocol = protocol;
                         p.instances = scale_.instances;
                         p.survival.after = scale_.after;
                         p.seed = o_.seed;
                         p.threads = threads_;
                         tune(p);
                         const auto [policy, checkpoint] = load();
                         torch::set_num_threads(threads_);
                         const auto j = run_protocol(policy, checkpoint, policy.config, p);
                         write_file_atomic((out_ / "results" / (name + ".json")).string(), j.dump(2) + "\n");
                         return true;
                       }});
  }

  void add_gait(const std::string& agent, const std::string& joint) {
    const std::string name = agent + "_" + joint;
    stages_.push_back({"gait of " + agent + " with " + joint + " locked", {"gait/" + name + ".svg"}, 1000,
                       [this, agent, joint, name] {
                         const rl::LoadedPolicy policy = rl::load_policy(final_checkpoint(agent));
                         const EnvSpec spec = EnvSpec::from_config(policy.config);
                         const FailureEvent lock = parse_failure_event("gait", joint + "@3:0.05", FailureKind::kLock, spec.robot);
                         const GaitTrace trace = record_gait(policy, policy.config, lock, 7, o_.seed, "flat");
                         write_file_atomic((out_ / "gait" / (name + ".svg")).string(),
                                           gait_svg(trace, default_label(policy) + ", flat ground"));
                         return true;
                       }});
  }

  bool write_report() {
    const std::string preface =
        "Made by `ftquad reproduce --scale " + scale_.name + " --out " + o_.out + "` (B = " + fmt(scale_.budget / 1e6) +
        "M frames, " + std::to_string(scale_.instances) + " instances per terrain, S = " + fmt(scale_.after) +
        " s, seed " + std::to_string(o_.seed) + ") on " + machine() + ".";
    const Report r = make_report(read_report_inputs({(out_ / "results").string(), (out_ / "gait").string(), (out_ / "curves").string()}),
                                 "ftquad reproduction (" + scale_.name + " scale)", preface);
    write_file_atomic((out_ / "report.html").string(), r.html);
    write_file_atomic((out_ / "report.md").string(), r.markdown);
    return true;
  }

  ReproduceOptions o_;
  const Scale& scale_;
  fs::path out_;
  const std::atomic<bool>& stop_;
  int threads_;
  std::vector<Stage> stages_;
  std::map<std::string, fs::path> kept_;  // each trained agent's kept final checkpoint
};

}  // namespace

bool reproduce(const ReproduceOptions& o, const std::atomic<bool>& stop) { return Reproduction(o, stop).run(); }

}  // namespace ftquad::eval
