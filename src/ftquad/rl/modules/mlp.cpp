#include "ftquad/rl/modules/mlp.h"

namespace ftquad::rl {

torch::nn::Sequential mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
  torch::nn::Sequential net;
  for (int64_t h : hidden) {
    net->push_back(torch::nn::Linear(in, h));
    net->push_back(torch::nn::ELU());
    in = h;
  }
  net->push_back(torch::nn::Linear(in, out));
  return net;
}

}  // namespace ftquad::rl
