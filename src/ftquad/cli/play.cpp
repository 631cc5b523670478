// `ftquad play`: a trained policy in MuJoCo's renderer, in a window (keys to lock or free a
// joint, reset, change terrain, follow the robot) and/or recorded to mp4 through ffmpeg
// (--headless: no window shown; under xvfb-run it needs no display).
#include <GLFW/glfw3.h>

#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/realtime.h"
#include "ftquad/rl/checkpoint/checkpoint.h"
#include "ftquad/rl/algorithm/env_tensors.h"
#include "ftquad/viewer/renderer.h"
#include "ftquad/viewer/video.h"

namespace ftquad::cli {
namespace {

struct PlayOptions {
  ConfigOptions config;
  std::string checkpoint, terrain, video;
  std::vector<std::string> locks;
  double seconds = 10;
  bool headless = false;
  int width = 1280, height = 720;
  unsigned long seed = 1;
};

const std::vector<std::string> kTerrains = {"flat", "smooth_slope", "rough_slope", "discrete", "stairs"};

class Player {
 public:
  Player(const PlayOptions& o) : o_(o), policy_(rl::load_policy(o.checkpoint)) {
    cfg_ = o.config.load_over(policy_.config);
    const std::string first = o.terrain.empty() ? cfg_.strs("terrain.types").at(0) : o.terrain;
    const auto it = std::find(kTerrains.begin(), kTerrains.end(), first);
    if (it == kTerrains.end()) throw InputError("unknown terrain '" + first + "' (flat, smooth_slope, rough_slope, discrete, stairs)");
    terrain_ = static_cast<int>(it - kTerrains.begin());
    make_env();
    renderer_ = std::make_unique<viewer::Renderer>(env_->scene().model(), o.width, o.height, !o.headless);
    renderer_->follow(env_->scene().robot().trunk_body);
  }

  void run() {
    std::optional<viewer::VideoWriter> video;
    const double dt = env_->spec().task.control_dt();
    if (!o_.video.empty()) video.emplace(o_.video, o_.width, o_.height, 1 / dt);
    const long steps = std::lround(o_.seconds / dt);
    const double start = deploy::monotonic_s();
    long k = 0;
    for (long tick = 0; k < steps; ++tick) {
      if (!o_.headless) {
        if (renderer_->closed() || !handle_keys()) break;
        renderer_->show(env_->data(0), overlay());
        deploy::sleep_until(start + tick * dt);
      }
      if (paused_) continue;
      step();
      ++k;
      if (video) video->write(renderer_->frame(env_->data(0)));
    }
    if (video) {
      video->finish();
      std::cout << "wrote " << o_.video << " (" << video->frames() << " frames, " << video->frames() * dt << " s)\n";
    }
  }

 private:
  void make_env() {
    Config cfg = cfg_;
    cfg.set("terrain.types", YAML::Node(std::vector<std::string>{kTerrains[terrain_]}));
    EnvSpec spec = EnvSpec::from_config(cfg);
    if (!o_.locks.empty()) {
      spec.failure.schedule.clear();
      for (const auto& l : o_.locks) spec.failure.schedule.push_back(parse_failure_event("--lock", l, FailureKind::kLock, spec.robot));
    }
    spec.task.episode_length_s = std::max(spec.task.episode_length_s, o_.seconds);
    env_ = std::make_unique<VecEnv>(spec, 1, 1, o_.seed);
    env_->reset();
  }

  void step() {
    torch::NoGradGuard no_grad;
    const auto action = policy_.agent->act(rl::obs_tensor(*env_), rl::history_tensor(*env_), rl::privileged_tensor(*env_), policy_.student)
                            .contiguous();
    env_->step(action.data_ptr<float>());
  }

  // False when the user quits.
  bool handle_keys() {
    for (int key : renderer_->take_keys()) {
      switch (key) {
        case GLFW_KEY_ESCAPE: case GLFW_KEY_Q: return false;
        case GLFW_KEY_J: joint_ = (joint_ + 1) % kNumJoints; break;
        case GLFW_KEY_K: joint_ = (joint_ + kNumJoints - 1) % kNumJoints; break;
        case GLFW_KEY_L: env_->add_failure(0, {joint_, FailureKind::kLock, env_->episode_time(0), 0.0}); break;
        case GLFW_KEY_U: env_->clear_failures(0); break;
        case GLFW_KEY_R: env_->reset(); break;
        case GLFW_KEY_F: follow_ = !follow_; renderer_->follow(follow_ ? env_->scene().robot().trunk_body : -1); break;
        case GLFW_KEY_SPACE: paused_ = !paused_; break;
        case GLFW_KEY_T:
          terrain_ = (terrain_ + 1) % static_cast<int>(kTerrains.size());
          make_env();
          renderer_->set_model(env_->scene().model());
          break;
        default: break;
      }
    }
    return true;
  }

  std::string overlay() const {
    std::ostringstream s;
    const FailureState& f = env_->failures(0);
    s << "t " << env_->episode_time(0) << " s   terrain " << kTerrains[terrain_] << (paused_ ? "   (paused)" : "") << "\n"
      << "joint " << env_->spec().robot.joints[joint_] << " (J/K)   L lock   U free all   R reset   T terrain   F follow   Space pause   Esc quit\n";
    for (int e = 0; e < f.count; ++e)
      s << env_->spec().robot.joints[f.events[e].joint] << (f.active[e] ? " locked" : " locks") << " at " << f.events[e].time << " s\n";
    return s.str();
  }

  PlayOptions o_;
  rl::LoadedPolicy policy_;
  Config cfg_;
  std::unique_ptr<VecEnv> env_;
  std::unique_ptr<viewer::Renderer> renderer_;
  int terrain_ = 0, joint_ = 0;
  bool follow_ = true, paused_ = false;
};

}  // namespace

void add_play(CLI::App& app) {
  auto o = std::make_shared<PlayOptions>();
  CLI::App* cmd = app.add_subcommand("play", "watch a policy in MuJoCo's renderer (window and/or mp4 video)");
  o->config.add_to(cmd, "the config stored in the checkpoint");
  cmd->add_option("--checkpoint", o->checkpoint, "training checkpoint or policy.pt")->required();
  cmd->add_option("--terrain", o->terrain, "terrain type (T in the window cycles through them)");
  cmd->add_option("--lock", o->locks, "hardlock JOINT at TIME s, range +-TOL rad (repeatable): JOINT@TIME[:TOL]");
  cmd->add_option("--seconds", o->seconds, "simulated seconds (default 10)");
  cmd->add_option("--video", o->video, "record an mp4 (needs ffmpeg)");
  cmd->add_flag("--headless", o->headless, "no window (with --video; under `xvfb-run -a` where there is no display)");
  cmd->add_option("--size", o->width, "video width in pixels (height = 9/16 of it; default 1280)");
  cmd->add_option("--seed", o->seed, "env seed (default 1)");
  cmd->callback([o] {
    if (o->headless && o->video.empty()) throw InputError("--headless shows nothing: give --video FILE.mp4");
    if (!(o->seconds > 0)) throw InputError("--seconds must be positive");
    if (o->width < 64 || o->width > 3840) throw InputError("--size must be within 64..3840");
    o->width -= o->width % 16;
    o->height = o->width * 9 / 16;
    Player(*o).run();
  });
}

}  // namespace ftquad::cli
