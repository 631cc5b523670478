#pragma once
// Checkpoints (everything a run needs to continue) and the deployable policy (policy.pt:
// normalisers + student phi + pi, or mu + pi for a teacher). Both are LibTorch archives
// written to a temporary file and renamed, so a crash never leaves half a file, and both
// carry the architecture line, the resolved config they were trained with and the MuJoCo
// version they were trained under.
#include <torch/torch.h>

#include <optional>
#include <string>

#include "ftquad/common/config.h"
#include "ftquad/rl/modules/networks.h"

namespace ftquad::rl {

// Counters and schedules of a run, besides the networks and optimisers.
struct TrainState {
  int64_t iteration = 0, frames = 0;
  double wall_s = 0, learning_rate = 0;
  int schedule_held = 0, schedule_ramp = -1;
  int64_t schedule_ramp_start = -1;  // frames when alpha's ramp began
  // The budget the penalty curriculum and alpha's budget ramp are laid over: the run's at its
  // first start, kept by a resume with a larger one (-1: an older checkpoint, none kept).
  int64_t curriculum_frames = -1;
  std::vector<int> terrain_levels;  // the curriculum's, one per env (empty: an older checkpoint)
  torch::Tensor rng;                // LibTorch's CPU generator
  std::string mujoco;               // the MuJoCo it trained under ("": this build's)
};

void save_checkpoint(const std::string& path, Agent agent, torch::optim::Adam& optimizer,
                     torch::optim::Adam& adaptor_optimizer, const TrainState& state, const std::string& config_yaml);
// Restores into agent and optimisers built from the same config; returns the state.
TrainState load_checkpoint(const std::string& path, Agent& agent, torch::optim::Adam& optimizer,
                           torch::optim::Adam& adaptor_optimizer);

// A [T] run's checkpoint as [SS]'s phase 1 or [JT]'s start: normalisers, mu, pi, critic and
// log_std (phi stays as built), and with `optimizer` its optimiser's state (over the same
// parameters). Returns the teacher's counters.
TrainState load_teacher(const std::string& path, Agent& agent, torch::optim::Adam* optimizer = nullptr);

void save_policy(const std::string& path, Agent agent, bool student, const std::string& config_yaml);

// A policy to run: from a checkpoint or a policy.pt, rebuilt from the config stored in it.
struct LoadedPolicy {
  Agent agent{nullptr};
  bool student = true;         // acts on z_hat (else on the teacher's z)
  bool has_teacher = false;    // mu is loaded (training checkpoints and teachers' policies)
  int64_t trained_frames = 0;  // a training checkpoint's frames so far (0: a policy.pt)
  Config config;               // the training config
  std::string mujoco;          // the MuJoCo it was trained under
};
LoadedPolicy load_policy(const std::string& path);
// The file's training config (checkpoint or policy.pt).
Config stored_config(const std::string& path);

}  // namespace ftquad::rl
