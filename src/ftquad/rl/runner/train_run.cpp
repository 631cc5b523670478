#include "ftquad/rl/runner/train_run.h"

#include <filesystem>

#include "ftquad/common/error.h"
#include "ftquad/common/thread_pool.h"

namespace ftquad::rl {

namespace fs = std::filesystem;

namespace {

int64_t frames_key(const Config& cfg, const std::string& key) {
  const double v = cfg.num(key);
  if (v < 0) throw InputError("'" + key + "' must not be negative");
  return static_cast<int64_t>(v);
}

}  // namespace

TrainSpec TrainSpec::from_config(const Config& cfg) {
  TrainSpec s;
  s.method = method_of(cfg);
  int seed = 0;
  cfg.read("train", {{"envs", s.envs},
                     {"threads", s.threads},
                     {"seed", seed},
                     {"ss.teacher", s.ss_teacher},
                     {"stagger_episodes", s.stagger},
                     {"checkpoint_every", s.checkpoint_every},
                     {"progress", s.progress},
                     {"jt.adaptation_moves_mu", s.adaptation_moves_mu},
                     {"jt.regularization.weight", s.jt_regularization},
                     {"jt.regularization.ramp_end_fraction", s.jt_regularization_end},
                     {"jt.dagger_every", s.jt_dagger_every},
                     {"jt.teacher", s.jt_teacher},
                     {"eval.every", s.eval_every},
                     {"eval.episodes", s.eval_episodes},
                     {"eval.seconds", s.eval_seconds},
                     {"eval.failures", s.eval_failures},
                     {"ss.learning_rate", s.ss_learning_rate},
                     {"ss.epochs", s.ss_epochs},
                     {"ss.minibatches", s.ss_minibatches}});
  if (s.envs < 1) throw InputError("'train.envs' must be at least 1");
  if (s.threads < 0) throw InputError("'train.threads' must not be negative");
  s.threads = resolve_threads(s.threads);
  s.seed = static_cast<unsigned long>(seed);
  s.frames = frames_key(cfg, "train.frames");
  s.ss_phase1 = frames_key(cfg, "train.ss.phase1_frames");
  s.ss_phase2 = frames_key(cfg, "train.ss.phase2_frames");
  if (s.jt_regularization < 0 || !(s.jt_regularization_end > 0 && s.jt_regularization_end <= 1) ||
      s.jt_dagger_every < 0)
    throw InputError(
        "'train.jt.regularization' needs weight >= 0 and 0 < ramp_end_fraction <= 1, 'train.jt.dagger_every' >= 0");
  const std::string rollouts = cfg.str("train.ss.rollouts");
  if (rollouts != "student" && rollouts != "teacher")
    throw InputError("'train.ss.rollouts' is '" + rollouts + "'; it takes student or teacher");
  s.ss_teacher_rollouts = rollouts == "teacher";
  if (s.checkpoint_every < 1) throw InputError("'train.checkpoint_every' must be at least 1");
  if (s.eval_every < 0 || s.eval_episodes < 1 || !(s.eval_seconds > 0))
    throw InputError("'train.eval' needs every >= 0, episodes >= 1 and seconds > 0");
  if (s.ss_epochs < 1 || s.ss_minibatches < 1)
    throw InputError("'train.ss.epochs' and '.minibatches' must be at least 1");
  return s;
}

std::string newest_checkpoint(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoints";
  std::string best;
  if (!fs::is_directory(dir)) return best;
  for (const auto& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (name.rfind("iter_", 0) == 0 && f.path().extension() == ".pt" && f.path().string() > best)
      best = f.path().string();
  }
  return best;
}

}  // namespace ftquad::rl
