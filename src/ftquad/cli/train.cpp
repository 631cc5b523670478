// `ftquad train`: a teacher, joint-training or separate-supervised run into a run folder.
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>

#include "ftquad/cli/commands.h"
#include "ftquad/cli/launcher.h"
#include "ftquad/common/error.h"
#include "ftquad/rl/parallel/data_parallel.h"
#include "ftquad/rl/runner/trainer.h"

namespace ftquad::cli {
namespace {

namespace fs = std::filesystem;

struct TrainOptions {
  ConfigOptions config;
  double frames = -1, until = -1;
  int envs = -1, threads = -1;
  long seed = -1;
  std::string run_dir;
  bool resume = false;
  int nproc = 0;           // > 0: launch that many local ranks
  double timeout_s = 300;  // data parallel: how long a rank waits for the others
};

std::string default_run_dir(const std::string& config_file) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string stem = config_file.empty() ? "failure_jt_cnn" : fs::path(config_file).stem().string();
  return "runs/" + stem + "-" + stamp;
}

// The run's config: the file's (or the checkpoint's, on --resume) with the options applied.
// Ranks > 0 of a resumed job take rank 0's: its checkpoint may be on another machine.
Config resolve_config(const TrainOptions& o, const std::string& run_dir, const rl::DataParallel& dp) {
  Config cfg;
  if (o.resume && o.config.file.empty()) {
    if (dp.leader()) {
      const std::string checkpoint = rl::newest_checkpoint(run_dir);
      if (checkpoint.empty()) throw InputError("--resume: no checkpoint in '" + run_dir + "/checkpoints'");
      cfg = rl::stored_config(checkpoint);
    }
    cfg = o.config.load_over(Config::parse(dp.share("resumed_config", cfg.dump()), "rank 0's checkpoint"));
  } else {
    cfg = o.config.load("train/failure_jt_cnn.yaml");
  }
  if (o.frames >= 0) {
    const auto half = YAML::Node(static_cast<long>(o.frames / 2));
    if (rl::method_of(cfg) == rl::Method::kSeparateSupervised) {  // --frames is the total of both phases
      cfg.set("train.ss.phase1_frames", half);
      cfg.set("train.ss.phase2_frames", half);
    } else {
      cfg.set("train.frames", YAML::Node(static_cast<long>(o.frames)));
    }
  }
  if (o.envs >= 0) cfg.set("train.envs", YAML::Node(o.envs));
  if (o.threads >= 0) cfg.set("train.threads", YAML::Node(o.threads));
  if (o.seed >= 0) cfg.set("train.seed", YAML::Node(o.seed));
  return cfg;
}

void train(const TrainOptions& o, const rl::DataParallel& dp, const std::atomic<bool>& stop) {
  if (o.resume && o.run_dir.empty()) throw InputError("--resume needs --run-dir, the run folder to continue");
  const std::string run_dir = o.run_dir.empty() ? default_run_dir(o.config.file) : o.run_dir;
  rl::Trainer trainer(resolve_config(o, run_dir, dp), run_dir, o.resume, dp);
  if (dp.leader())
    std::cout << "training " << rl::method_name(trainer.spec().method) << " into " << run_dir << " ("
              << trainer.spec().envs << " envs, " << trainer.spec().threads << " threads"
              << (dp.world_size() > 1 ? " per rank, " + std::to_string(dp.world_size()) + " ranks" : "") << ", "
              << trainer.spec().total_frames() / 1e6 << "M frames)\n";
  if (dp.leader() && trainer.curriculum_frames() != trainer.spec().penalty_frames())
    std::cout << "the penalty curriculum (and alpha's budget ramp) follow the first start's budget, "
              << trainer.curriculum_frames() / 1e6 << "M frames\n";
  const auto until = static_cast<int64_t>(o.until);
  trainer.run(stop, -1, until);
  if (until >= 0 && trainer.frames() >= until && !trainer.finished()) {
    if (dp.leader())
      std::cout << "at " << trainer.frames() << " frames (--until " << until << "); checkpoint written."
                << " Continue with: ftquad train --run-dir " << run_dir << " --resume\n";
    return;
  }
  if (!trainer.finished()) {
    if (dp.leader())
      std::cout << "stopped at iteration " << trainer.iteration() << " (" << trainer.frames()
                << " frames); checkpoint written."
                << " Continue with: ftquad train --run-dir " << run_dir << " --resume\n";
    throw CLI::RuntimeError(130);
  }
  if (dp.leader())
    std::cout << "done: " << trainer.frames() << " frames in " << trainer.iteration() << " iterations; policy in "
              << run_dir << "/policy.pt\n";
}

void run(const TrainOptions& o) {
  if (o.nproc > 0) {
    if (std::getenv("WORLD_SIZE"))
      throw InputError("--nproc starts its own ranks: run it outside torchrun or another launcher");
    if (o.resume && o.run_dir.empty()) throw InputError("--resume needs --run-dir, the run folder to continue");
    rl::TrainSpec::from_config(resolve_config(o, o.run_dir, rl::single_process()));  // bad input ends here, once
    if (const int code = run_ranks(o.nproc); code != 0) throw CLI::RuntimeError(code);
    return;
  }
  // Installed until the error is printed: the launcher's SIGTERM to a rank that already
  // lost its peer must not end it before it says why.
  StopOnSignal stop;
  std::unique_ptr<rl::DataParallel> dp;
  try {
    dp = std::make_unique<rl::DataParallel>(rl::WorldSpec::from_environment(o.timeout_s));
    train(o, *dp, stop.flag());
  } catch (const rl::PeerError& e) {
    std::cerr << "ftquad: error: " << e.what() << "\n";
    throw CLI::RuntimeError(kExitPeerLost);
  } catch (const CLI::RuntimeError&) {
    throw;
  } catch (const std::exception& e) {
    if (dp) dp->report_failure(e.what());
    throw;
  }
}

}  // namespace

void add_train(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd =
      app.add_subcommand("train", "train a teacher, joint-training (JT) or separate-supervised (SS) policy");
  o->config.add_to(cmd, "configs/train/failure_jt_cnn.yaml");
  cmd->add_option("--frames", o->frames, "frame budget (env steps of all envs; for SS both phases, split equally)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--until", o->until,
                  "stop once the run has this many frames, with a checkpoint, its budget (and curricula) unchanged: "
                  "a point on the way that --resume goes on from")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--envs", o->envs, "parallel envs")->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "threads for physics and LibTorch (0: every core)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->seed, "random seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--run-dir", o->run_dir, "run folder (default runs/<config>-<time>)");
  cmd->add_flag("--resume", o->resume, "continue the run in --run-dir from its newest checkpoint");
  cmd->add_option("--nproc", o->nproc,
                  "data parallel: start this many ranks on this machine (--threads and --envs are per rank)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--timeout", o->timeout_s,
                  "data parallel: seconds a rank waits for the others before the job ends (default 300)")
      ->check(CLI::PositiveNumber);
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
