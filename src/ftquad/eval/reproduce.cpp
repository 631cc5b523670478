#include "ftquad/eval/reproduce.h"

#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "ftquad/common/config.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/common/thread_pool.h"
#include "ftquad/eval/agent_loader.h"
#include "ftquad/eval/gait.h"
#include "ftquad/eval/protocols.h"
#include "ftquad/eval/report.h"
#include "ftquad/eval/reproduce_runner.h"
#include "ftquad/eval/svg.h"
#include "ftquad/rl/modules/net_spec.h"
#include "ftquad/rl/runner/train_run.h"

namespace ftquad::eval {

namespace fs = std::filesystem;

const Scale& scale_named(const std::string& name) {
  // tiny: the plumbing in minutes. small: B sized so that the whole reproduction fits about
  // 8 hours on a 2-core machine (docs/evaluation.md: [JT] TCN and [SS] TCN set the pace), on the paper's
  // terrains with the level curriculum. paper: the paper's budgets and networks.
  static const std::vector<Scale> scales = {
      {"tiny",
       2048,
       "train",
       {"train.envs=16", "ppo.steps_per_env=8", "train.eval.every=0", "train.checkpoint_every=8",
        "env.episode_length_s=4", "failure.time=[0.5, 1.0]", "train.progress=off"},
       2,
       2},
      {"small",
       4e6,
       "train",
       {"terrain.types=[smooth_slope, rough_slope, discrete]", "train.curriculum.enabled=true"},
       200,
       20},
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
    if (item.empty() || used != item.size())
      throw InputError("--seeds: '" + item + "' in '" + text + "' is not a seed");
  }
  if (seeds.empty()) throw InputError("--seeds must name at least one training seed, got an empty list");
  return seeds;
}

namespace {

// A [JT] recipe of the 2026-12-17 rerun: the alpha ramp (train.jt.ramp) and the return
// criterion's share (train.jt.criterion.return_share, 0: off), with regularized online
// adaptation off, as every recipe of the rerun (the presets' since the gap study, which
// trains it as the closer "regularized"). An agent's name says its recipe
// (_ramp_<ramp>[_return<share>]): a change of the presets' default renames no finished run
// and leaves the rerun's page the rerun's.
struct Recipe {
  std::string ramp;
  double return_share = 0;
  std::string name() const { return "_ramp_" + ramp + (return_share > 0 ? "_return" + fmt(return_share) : ""); }
  void set(Config& cfg) const {
    cfg.set("train.jt.ramp", YAML::Node(ramp));
    cfg.set("train.jt.criterion.return_share", YAML::Node(return_share));
    cfg.set("train.jt.regularization.weight", YAML::Node(0.0));
  }
};

// Table I's [JT] CNN columns: either ramp without the return criterion, and the return
// criterion's (the presets' when the rerun trained, its Table II's, [JT] TCN's and the gap
// closers' control).
const Recipe kBudgetRampRecipe{"budget", 0}, kFixedRampRecipe{"iterations", 0}, kRerunRecipe{"iterations", 0.1};
// The series against B keeps the recipe the rerun trained it with (the fixed ramp, the
// preset then): under another recipe it is three runs of 4B more.
const Recipe& kSeriesRecipe = kFixedRampRecipe;

// Frames of one method relative to a teacher's frame, for the ETA: the small reproduction's
// own fps for the CNN students (its [SS] phase 2 is about as fast as a teacher), and bench
// learn's TCN / CNN ratio (1.65) for the TCN ones.
double frame_cost(rl::Method method, rl::AdaptorKind adaptor) {
  if (method == rl::Method::kTeacher) return 1;
  const double cnn = method == rl::Method::kJointTraining ? 1.45 : 1.05;
  return adaptor == rl::AdaptorKind::kTcn ? 1.65 * cnn : cnn;
}

std::string machine() {
  std::string cpu = "unknown CPU";
  try {
    const std::string info = read_file("/proc/cpuinfo");
    const auto at = info.find("model name");
    if (at != std::string::npos)
      cpu = info.substr(info.find(':', at) + 2, info.find('\n', at) - info.find(':', at) - 2);
  } catch (const InputError&) {
  }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
}

class Reproduction {
 public:
  Reproduction(const ReproduceOptions& o, const std::atomic<bool>& stop)
      : o_(o), scale_(scale_named(o.scale)), out_(o.out), stop_(stop), threads_(resolve_threads(o.threads)) {
    if (o.out.empty()) throw InputError("--out is required: the folder of the reproduction");
    for (const char* d : {"runs", "results", "gait", "curves", "teachers", "students", "budget"})
      fs::create_directories(out_ / d);
    // Most telling first, so that a stopped reproduction has the main answers: Table I's
    // denominator ([T] B, every seed), then [JT] CNN under each recipe with every seed, one
    // env after the other; Table II's evaluations; the series against B; the rest of Table I.
    const std::vector<std::string> envs = {"failure", "base"};
    for (const auto& env : envs) add_standing(env);
    for (const auto& env : envs) {
      for (unsigned long seed : seeds()) add_run(env, rl::Method::kTeacher, rl::AdaptorKind::kCnn, seed);
      for (const Recipe& recipe : {kBudgetRampRecipe, kFixedRampRecipe, kRerunRecipe})
        for (unsigned long seed : seeds())
          add_run(env, rl::Method::kJointTraining, rl::AdaptorKind::kCnn, seed, recipe);
    }
    // Table II's agents: [JT] CNN under the rerun's recipe, every seed.
    for (const auto& env : envs)
      for (unsigned long seed : seeds()) add_table2_evals(jt_cnn(env, seed), seed == o.seed);
    add_budget_series("failure");
    // The rest of Table I, every cell with every seed: [T] B/2, [SS] B/2+B/2 (the paper's
    // [JT]-against-[SS] pair) and [SS] B+B with each adaptor, and [JT] TCN.
    for (const auto& env : envs) {
      for (unsigned long seed : seeds()) add_run(env, rl::Method::kTeacher, rl::AdaptorKind::kCnn, seed, {}, true);
      const auto add_ss_cells = [&](rl::AdaptorKind kind) {
        for (bool half : {true, false})
          for (unsigned long seed : seeds()) add_ss(env, kind, half, seed);
      };
      add_ss_cells(rl::AdaptorKind::kCnn);
      for (unsigned long seed : seeds())
        add_run(env, rl::Method::kJointTraining, rl::AdaptorKind::kTcn, seed, kRerunRecipe);
      add_ss_cells(rl::AdaptorKind::kTcn);
    }
    for (const auto& env : envs) add_gap_study(env);
    add_gap_closers("failure");
    stages_.push_back({"write report.html and report.md", {}, 0, [this] { return write_report(); }});
  }

  bool run() const { return run_stages(stages_, out_); }

 private:
  fs::path run_dir(const std::string& agent) const { return out_ / "runs" / agent; }

  Config config(const std::string& preset) const {
    Config cfg = Config::load(Config::config_dir() + "/" + scale_.presets + "/" + preset + ".yaml");
    for (const auto& s : scale_.sets) cfg.set(s);
    cfg.set("train.threads", YAML::Node(o_.threads));
    cfg.set("train.seed", YAML::Node(static_cast<long>(o_.seed)));
    return cfg;
  }

  // A preset's run with `seed` and a budget of `frames`.
  Config run_config(const std::string& preset, unsigned long seed, long frames) const {
    Config cfg = config(preset);
    cfg.set("train.seed", YAML::Node(static_cast<long>(seed)));
    cfg.set("train.frames", YAML::Node(frames));
    return cfg;
  }
  // A [JT] preset's run under `recipe`.
  Config jt_config(const std::string& preset, unsigned long seed, long frames, const Recipe& recipe) const {
    Config cfg = run_config(preset, seed, frames);
    recipe.set(cfg);
    return cfg;
  }

  // Trains (or resumes) the run in `dir` to its budget, or to `until` frames when given:
  // true when it got there.
  bool train(const Config& cfg, const fs::path& dir, int64_t until = -1) {
    return rl::train_run(cfg, dir.string(), stop_, until);
  }

  // `prepare` runs when the stage starts, on a copy of `cfg` (for what exists only then).
  // A finished run leaves its curves (curves/<agent>.jsonl) and its final checkpoint
  // (teachers/<agent>.pt or students/<agent>.pt, what a pending evaluation loads): with
  // results/ and gait/ they are all the report and the later stages read, so the run folders
  // may go once they are there. The checkpoint is one of the stage's outputs only for the
  // teachers [SS] distils (add_run): folders from before the others were kept need not
  // train again.
  // `frames_left`: what is left to train when the stage starts (-1: `frames`), for the ETA.
  void add_train(const std::string& agent, const Config& cfg, double frames, std::function<void(Config&)> prepare = {},
                 double frames_left = -1) {
    const double cost = (frames_left < 0 ? frames : frames_left) *
                        frame_cost(rl::method_of(cfg), rl::parse_adaptor(cfg.str("networks.adaptor.kind")));
    const double total = static_cast<double>(rl::TrainSpec::from_config(cfg).total_frames());
    const bool teacher = rl::method_of(cfg) == rl::Method::kTeacher;
    const fs::path kept = out_ / (teacher ? teacher_checkpoint(agent) : "students/" + agent + ".pt");
    kept_[agent] = kept;
    stages_.push_back({"train " + agent + " (to " + fmt(total / 1e6) + "M frames)",
                       {curves(agent)},
                       cost,
                       [this, agent, cfg, prepare, kept] {
                         Config c = cfg;
                         if (prepare) prepare(c);
                         if (!train(c, run_dir(agent))) return false;
                         fs::copy_file(rl::newest_checkpoint(run_dir(agent).string()), kept,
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
    if (fs::exists(run_dir(agent))) return rl::newest_checkpoint(run_dir(agent).string());
    const fs::path& kept = kept_.at(agent);
    if (!fs::exists(kept))
      throw InputError(agent + " is trained (" + curves(agent) + ") but neither its run folder " +
                       run_dir(agent).string() + " nor its kept checkpoint " + kept.string() + " is there: delete " +
                       (out_ / curves(agent)).string() + " to train it again");
    return kept.string();
  }

  // The standing controller in the env's teacher preset: Table I's floor.
  void add_standing(const std::string& env) {
    const Config cfg = config(env + "_teacher");
    add_protocol_run(
        "standing_" + env + ".return", Protocol::kReturn, [env](ProtocolOptions& p) { p.env = env; },
        [cfg] {
          return std::pair{standing_agent(cfg), std::string()};
        });
  }

  // Training seeds: `seed` first, then the others of `seeds`.
  std::vector<unsigned long> seeds() const {
    std::vector<unsigned long> all = {o_.seed};
    for (unsigned long s : o_.seeds)
      if (s != o_.seed) all.push_back(s);
    return all;
  }
  std::string seed_suffix(unsigned long seed) const { return seed == o_.seed ? "" : "_seed" + std::to_string(seed); }

  // The rerun's [JT] CNN with `seed`: Table II's agent.
  std::string jt_cnn(const std::string& env, unsigned long seed) const {
    return env + "_jt_cnn" + kRerunRecipe.name() + seed_suffix(seed);
  }

  // A [T] or [JT] run of B (B/2 with `half`) and its return protocol. Every [T] run is its
  // own, with its penalty curriculum over its own budget, as the [JT] and [SS] runs it is
  // compared with (a [T] B trained on from [T] B/2 would get its penalties whole at B/4).
  // Agent: <env>_teacher[_half] or <env>_jt_<adaptor><recipe.name()>, then _seed<k> for a
  // seed other than `seed`.
  void add_run(const std::string& env, rl::Method m, rl::AdaptorKind kind, unsigned long seed,
               const Recipe& recipe = {}, bool half = false) {
    const bool teacher = m == rl::Method::kTeacher;
    const std::string preset = env + (teacher ? std::string("_teacher") : std::string("_jt_") + rl::adaptor_name(kind));
    const std::string agent = (teacher ? preset + (half ? "_half" : "") : preset + recipe.name()) + seed_suffix(seed);
    const long b = static_cast<long>(half ? scale_.budget / 2 : scale_.budget);
    const Config cfg = teacher ? run_config(preset, seed, b) : jt_config(preset, seed, b, recipe);
    add_train(agent, cfg, b);
    if (teacher) stages_.back().outputs.push_back(teacher_checkpoint(agent));  // what [SS] distils
    add_protocol(agent, Protocol::kReturn, [env](ProtocolOptions& p) { p.env = env; });
  }

  // [SS] B/2+B/2 or B+B with `seed`: phase 1 is the [T] run of the same budget and seed,
  // phase 2 phi. Agent: <env>_ss_<adaptor>[_half], then _seed<k> for a seed other than `seed`.
  void add_ss(const std::string& env, rl::AdaptorKind kind, bool half, unsigned long seed) {
    const std::string agent = env + "_ss_" + rl::adaptor_name(kind) + (half ? "_half" : "") + seed_suffix(seed);
    const long b = static_cast<long>(half ? scale_.budget / 2 : scale_.budget);
    const fs::path teacher = out_ / teacher_checkpoint(env + (half ? "_teacher_half" : "_teacher") + seed_suffix(seed));
    add_distilled(agent, env + "_ss_" + rl::adaptor_name(kind), seed, b, teacher);
    add_protocol(agent, Protocol::kReturn, [env](ProtocolOptions& p) { p.env = env; });
  }
  void add_distilled(const std::string& agent, const std::string& preset, unsigned long seed, long phase_frames,
                     const fs::path& teacher, const std::vector<std::string>& sets = {}) {
    Config cfg = config(preset);
    for (const auto& s : sets) cfg.set(s);
    cfg.set("train.seed", YAML::Node(static_cast<long>(seed)));
    cfg.set("train.ss.phase1_frames", YAML::Node(phase_frames));
    cfg.set("train.ss.phase2_frames", YAML::Node(phase_frames));
    add_train(agent, cfg, phase_frames,
              [teacher](Config& c) { c.set("train.ss.teacher", YAML::Node(teacher.string())); });
  }

  // [JT] against [T] as B grows: [T] and [JT] CNN (kSeriesRecipe) at 4B with every seed,
  // their returns at B/2, B and 2B on the way (checkpoints of the same runs, kept in budget/),
  // and at 4B; [SS] CNN 2B+2B (seed `seed`) from a [T] 2B. Results carry study "budget",
  // which keeps them out of Table I; agents <env>_teacher_<4B>M..., <env>_jt_cnn_ramp_<ramp>_<4B>M...
  void add_budget_series(const std::string& env) {
    const double series = 4 * scale_.budget;
    const std::string tag = "_" + fmt(series / 1e6, 6) + "M";
    auto budget_study = [env](ProtocolOptions& p) {
      p.env = env;
      p.study = "budget";
    };
    for (const bool teacher : {true, false})
      for (unsigned long seed : seeds()) {
        const std::string preset = env + (teacher ? "_teacher" : "_jt_cnn");
        const std::string agent = preset + (teacher ? "" : kSeriesRecipe.name()) + tag + seed_suffix(seed);
        const long frames = static_cast<long>(series);
        const Config cfg = teacher ? run_config(preset, seed, frames) : jt_config(preset, seed, frames, kSeriesRecipe);
        const double cost = frame_cost(rl::method_of(cfg), rl::AdaptorKind::kCnn);
        double done = 0;
        for (const double point : {scale_.budget / 2, scale_.budget, 2 * scale_.budget}) {
          const std::string name = agent + "_at_" + fmt(point / 1e6, 6) + "M";
          const std::string kept = "budget/" + name + ".pt";
          // Done once its evaluation is: budget/ need not travel with the other folders.
          stages_.push_back(
              {"train " + agent + " to " + fmt(point / 1e6) + "M of its " + fmt(series / 1e6) + "M frames",
               {"results/" + name + ".return.json"},
               (point - done) * cost,
               [this, agent, cfg, point, kept] {
                 if (!train(cfg, run_dir(agent), static_cast<int64_t>(point))) return false;
                 fs::copy_file(rl::newest_checkpoint(run_dir(agent).string()), out_ / kept,
                               fs::copy_options::overwrite_existing);
                 return true;
               }});
          add_protocol_run(name + ".return", Protocol::kReturn, budget_study, [this, kept] {
            const std::string checkpoint = (out_ / kept).string();
            return std::pair{load_agent(checkpoint, threads_), checkpoint};
          });
          done = point;
        }
        add_train(agent, cfg, series, {}, series - done);
        add_protocol(agent, Protocol::kReturn, budget_study);
      }
    const std::string teacher = env + "_teacher_" + fmt(2 * scale_.budget / 1e6, 6) + "M";
    add_train(teacher, run_config(env + "_teacher", o_.seed, static_cast<long>(2 * scale_.budget)), 2 * scale_.budget);
    stages_.back().outputs.push_back(teacher_checkpoint(teacher));
    const std::string ss = env + "_ss_cnn" + tag + "_half";
    add_distilled(ss, env + "_ss_cnn", o_.seed, static_cast<long>(2 * scale_.budget),
                  out_ / teacher_checkpoint(teacher));
    add_protocol(ss, Protocol::kReturn, budget_study);
  }

  // The student's gap study (docs/results/gap.md), after the paper's tables, every seed: the
  // split on Table I's own [T] B (its height map flattened) and Table II's [JT] CNN (the
  // latent protocol; in FailureEnv its failure detection from the truth), the blind teacher
  // (no height map) at B, and in FailureEnv [SS] CNN B/2+B/2 with phase 2 on its teacher's
  // rollouts. Results carry study "gap", which keeps them out of the paper's tables; the
  // agents' names are scripts/gap_study.sh's and gap_train.sh's with the rerun's.
  void add_gap_study(const std::string& env) {
    const auto gap = [env](ProtocolOptions& p) {
      p.env = env;
      p.study = "gap";
    };
    const long b = static_cast<long>(scale_.budget);
    for (unsigned long seed : seeds()) {
      const std::string jt = jt_cnn(env, seed), teacher = env + "_teacher" + seed_suffix(seed);
      add_protocol(jt, Protocol::kLatent, gap);
      add_protocol_run(teacher + ".flat_heights.return", Protocol::kReturn, gap, [this, teacher] {
        const std::string checkpoint = final_checkpoint(teacher);
        EvaluatedAgent flat = load_agent(checkpoint, threads_);
        flat.config.set("terrain.height_map", YAML::Node("flat"));
        return std::pair{flat, checkpoint};
      });
      if (env == "failure")
        for (const Protocol protocol : {Protocol::kReturn, Protocol::kSurvival})
          add_protocol_run(jt + ".true_failure." + protocol_name(protocol), protocol, gap, [this, jt] {
            const std::string checkpoint = final_checkpoint(jt);
            return std::pair{agent_of(rl::load_policy(checkpoint), true), checkpoint};
          });
      const std::string blind = env + "_teacher_blind" + seed_suffix(seed);
      Config cfg = run_config(env + "_teacher", seed, b);
      cfg.set("terrain.height_map", YAML::Node("none"));
      add_train(blind, cfg, b);
      add_protocol(blind, Protocol::kReturn, gap);
      if (env != "failure") continue;
      const std::string cloned = env + "_ss_cnn_half_teacher_rollouts" + seed_suffix(seed);
      add_distilled(cloned, env + "_ss_cnn", seed, b / 2,
                    out_ / teacher_checkpoint(env + "_teacher_half" + seed_suffix(seed)),
                    {"train.ss.rollouts=teacher"});
      for (const Protocol protocol : {Protocol::kReturn, Protocol::kSurvival}) add_protocol(cloned, protocol, gap);
    }
  }

  // The closers' names and keys (configs/train/gap/closers.yaml, scripts/gap_closers.sh's too).
  static std::vector<std::pair<std::string, std::string>> gap_closer_sets() {
    const std::string path = Config::config_dir() + "/train/gap/closers.yaml";
    std::vector<std::pair<std::string, std::string>> sets;
    for (const auto& closer : load_mapping(path)) {
      if (!closer.first.IsScalar() || !closer.second.IsScalar())
        throw InputError("'" + path + "' must map each closer's name to one key=value");
      sets.emplace_back(closer.first.Scalar(), closer.second.Scalar());
    }
    return sets;
  }

  // The field's gap closers (docs/learning.md "Gap closers"), every seed: the rerun's [JT]
  // CNN with one closer each, beside Table I's [T] B and [JT] CNN of the seed, and [JT] from
  // Table I's [T] B/2 of the seed to B (the public reproduction's recipe; against [SS] CNN
  // B/2+B/2 from the same teacher). Agents <the rerun's [JT] CNN>_<closer>, study "gap".
  void add_gap_closers(const std::string& env) {
    const auto gap = [env](ProtocolOptions& p) {
      p.env = env;
      p.study = "gap";
    };
    const long b = static_cast<long>(scale_.budget);
    const std::string preset = env + "_jt_cnn", stem = preset + kRerunRecipe.name();
    const auto closers = gap_closer_sets();
    for (unsigned long seed : seeds()) {
      for (const auto& [closer, set] : closers) {
        Config cfg = jt_config(preset, seed, b, kRerunRecipe);
        cfg.set(set);
        const std::string agent = stem + "_" + closer + seed_suffix(seed);
        add_train(agent, cfg, b);
        add_protocol(agent, Protocol::kReturn, gap);
      }
      const std::string agent = stem + "_from_teacher" + seed_suffix(seed);
      const fs::path teacher = out_ / teacher_checkpoint(env + "_teacher_half" + seed_suffix(seed));
      add_train(
          agent, jt_config(preset, seed, b, kRerunRecipe), b,
          [teacher](Config& c) { c.set("train.jt.teacher", YAML::Node(teacher.string())); }, b / 2.0);
      add_protocol(agent, Protocol::kReturn, gap);
    }
  }

  // Table II's protocols for a [JT] CNN agent: survival with every seed; with `all`, the
  // lock modes, several joints and the gait diagrams too.
  void add_table2_evals(const std::string& agent, bool all) {
    add_protocol(agent, Protocol::kSurvival, [](ProtocolOptions&) {});
    if (!all) return;
    add_protocol(agent, Protocol::kLockModes, [](ProtocolOptions&) {});
    for (const auto& [k, placement] :
         {std::pair{2, "across_legs"}, std::pair{3, "same_leg"}, std::pair{3, "across_legs"}})
      add_protocol(
          agent, Protocol::kMulti,
          [k = k, placement = std::string(placement)](ProtocolOptions& p) {
            p.joints = k;
            p.placement = placement;
          },
          "_" + std::to_string(k) + "_" + placement);
    for (const char* lock : {"FR_thigh", "RL_calf"}) add_gait(agent, lock);
  }

  void add_protocol(const std::string& agent, Protocol protocol, std::function<void(ProtocolOptions&)> tune,
                    const std::string& suffix = "") {
    add_protocol_run(agent + "." + protocol_name(protocol) + suffix, protocol, tune, [this, agent] {
      const std::string checkpoint = final_checkpoint(agent);
      return std::pair{load_agent(checkpoint, threads_), checkpoint};
    });
  }

  // `load` gives the agent and its checkpoint's path when the stage runs.
  void add_protocol_run(const std::string& name, Protocol protocol, std::function<void(ProtocolOptions&)> tune,
                        std::function<std::pair<EvaluatedAgent, std::string>()> load) {
    // Robot-steps of the protocol (three terrains, ~1000 steps a robot; return runs the
    // teacher too, lock_modes six rows on one terrain), an env step costing ~half a frame.
    const double cost = scale_.instances * 3.0 *
                        (protocol == Protocol::kLockModes || protocol == Protocol::kReturn ? 2 : 1) * 1000 * 0.5;
    stages_.push_back({"evaluate " + name, {"results/" + name + ".json"}, cost, [this, protocol, tune, load, name] {
                         ProtocolOptions p;
                         p.protocol = protocol;
                         p.instances = scale_.instances;
                         p.survival.after = scale_.after;
                         p.seed = o_.seed;
                         p.threads = threads_;
                         tune(p);
                         const auto [agent, checkpoint] = load();
                         const auto j = run_protocol(agent, checkpoint, agent.config, p);
                         write_file_atomic((out_ / "results" / (name + ".json")).string(), j.dump(2) + "\n");
                         return true;
                       }});
  }

  void add_gait(const std::string& agent, const std::string& joint) {
    const std::string name = agent + "_" + joint;
    stages_.push_back({"gait of " + agent + " with " + joint + " locked",
                       {"gait/" + name + ".svg"},
                       1000,
                       [this, agent, joint, name] {
                         const EvaluatedAgent trained = load_agent(final_checkpoint(agent));
                         const EnvSpec spec = EnvSpec::from_config(trained.config);
                         const FailureEvent lock =
                             parse_failure_event("gait", joint + "@3:0.05", FailureKind::kLock, spec.robot);
                         const GaitTrace trace = record_gait(trained, trained.config, lock, 7, o_.seed, "flat");
                         write_file_atomic((out_ / "gait" / (name + ".svg")).string(),
                                           gait_svg(trace, default_label(trained) + ", flat ground"));
                         return true;
                       }});
  }

  bool write_report() {
    const std::string preface = "Made by `ftquad reproduce --scale " + scale_.name + " --out " + o_.out +
                                "` (B = " + fmt(scale_.budget / 1e6) + "M frames, " + std::to_string(scale_.instances) +
                                " instances per terrain, S = " + fmt(scale_.after) + " s, seed " +
                                std::to_string(o_.seed) + ") on " + machine() + ".";
    const Report r = make_report(
        read_report_inputs({(out_ / "results").string(), (out_ / "gait").string(), (out_ / "curves").string()}),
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
