// `ftquad train`: a teacher, joint-training or separate-supervised run into a run folder.
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/rl/trainer.h"

namespace ftquad::cli {
namespace {

namespace fs = std::filesystem;

struct TrainOptions {
  ConfigOptions config;
  double frames = -1;
  int envs = -1, threads = -1;
  long seed = -1;
  std::string run_dir;
  bool resume = false;
};

std::string default_run_dir(const std::string& config_file) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string stem = config_file.empty() ? "failure_jt_cnn" : fs::path(config_file).stem().string();
  return "runs/" + stem + "-" + stamp;
}

void run(const TrainOptions& o) {
  if (o.resume && o.run_dir.empty()) throw InputError("--resume needs --run-dir, the run folder to continue");
  const std::string run_dir = o.run_dir.empty() ? default_run_dir(o.config.file) : o.run_dir;
  // A resumed run keeps its own config unless another is given.
  Config cfg;
  if (o.resume && o.config.file.empty()) {
    const std::string checkpoint = rl::Trainer::newest_checkpoint(run_dir);
    if (checkpoint.empty()) throw InputError("--resume: no checkpoint in '" + run_dir + "/checkpoints'");
    cfg = rl::stored_config(checkpoint);
    for (const auto& s : o.config.sets) cfg.set(s);
  } else {
    cfg = o.config.load("train/failure_jt_cnn.yaml");
  }
  if (o.frames >= 0) {
    const auto half = YAML::Node(static_cast<long>(o.frames / 2));
    if (cfg.str("train.method") == "ss") {  // --frames is the total of both phases
      cfg.set("train.ss.phase1_frames", half);
      cfg.set("train.ss.phase2_frames", half);
    } else {
      cfg.set("train.frames", YAML::Node(static_cast<long>(o.frames)));
    }
  }
  if (o.envs >= 0) cfg.set("train.envs", YAML::Node(o.envs));
  if (o.threads >= 0) cfg.set("train.threads", YAML::Node(o.threads));
  if (o.seed >= 0) cfg.set("train.seed", YAML::Node(o.seed));

  rl::Trainer trainer(cfg, run_dir, o.resume);
  std::cout << "training " << trainer.spec().method << " into " << run_dir << " (" << trainer.spec().envs << " envs, "
            << trainer.spec().threads << " threads, " << trainer.spec().total_frames() / 1e6 << "M frames)\n";
  {
    StopOnSignal stop;
    trainer.run(stop.flag());
  }
  if (!trainer.finished()) {
    std::cout << "stopped at iteration " << trainer.iteration() << " (" << trainer.frames() << " frames); checkpoint written."
              << " Continue with: ftquad train --run-dir " << run_dir << " --resume\n";
    throw CLI::RuntimeError(130);
  }
  std::cout << "done: " << trainer.frames() << " frames in " << trainer.iteration() << " iterations; policy in " << run_dir
            << "/policy.pt\n";
}

}  // namespace

void add_train(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "train a teacher, joint-training (JT) or separate-supervised (SS) policy");
  o->config.add_to(cmd, "configs/train/failure_jt_cnn.yaml");
  cmd->add_option("--frames", o->frames, "frame budget (env steps of all envs; for SS both phases, split equally)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--envs", o->envs, "parallel envs")->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "threads for physics and LibTorch (0: every core)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->seed, "random seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--run-dir", o->run_dir, "run folder (default runs/<config>-<time>)");
  cmd->add_flag("--resume", o->resume, "continue the run in --run-dir from its newest checkpoint");
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
