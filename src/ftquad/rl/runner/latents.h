#pragma once
// A student's latents at the current step of every env, for measuring how its estimate
// follows its teacher's (eval/latent_study.h): z = mu(p), z_hat = phi(history), and z_hat's
// coordinate along mu's failure direction. For a failure of joint J (the privileged input's
// flag f_t = J, 1-based; 0 before any failure) that direction at the robot's own privileged
// input p is u = mu(p | f = J) - mu(p | f = 0), p with its flag alone changed, and the
// coordinate s = <z_hat - mu(p | f = 0), u> / |u|^2 is 0 where z_hat holds no failure and 1
// where it holds J's failure as the teacher does. No LibTorch here: the study reads these.
#include <functional>
#include <vector>

#include "ftquad/env/vec_env.h"

namespace ftquad::rl {

struct Latents {
  int dim = 0;                  // D, the size of z and z_hat
  std::vector<float> z, z_hat;  // num_envs x D, row-major
  std::vector<float> failure;   // s, one per env
};

// Fills `out` for every env of `env` at its current observations, s along the failure of
// joint flags[i] (1-based) for env i, and `actions` (num_envs x action_dim) with the
// student's own, pi(o, z_hat), from the same z_hat (phi runs once a step).
using LatentProbe = std::function<void(const VecEnv& env, const std::vector<int>& flags, Latents& out, float* actions)>;

}  // namespace ftquad::rl
