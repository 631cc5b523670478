#pragma once
// The multilayer perceptrons of the paper's networks: the teacher encoder mu, the policy pi
// (the actor) and the critic.
#include <torch/torch.h>

#include <vector>

namespace ftquad::rl {

// ELU MLP with linear output.
torch::nn::Sequential mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out);

}  // namespace ftquad::rl
