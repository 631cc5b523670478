#pragma once
// The inputs' running normaliser, which travels with the networks into checkpoints and the
// deployable policy.
#include <torch/torch.h>

namespace ftquad::rl {

// Running mean and variance of each input value, x -> (x - mean) / (std + 0.01).
class NormalizerImpl : public torch::nn::Module {
 public:
  NormalizerImpl(int64_t dim, bool enabled);
  torch::Tensor forward(const torch::Tensor& x) const;  // any leading dims, last = dim
  void update(const torch::Tensor& batch_mean, const torch::Tensor& batch_var, double batch_count);  // of raw values
  torch::Tensor mean, var, count;

 private:
  bool enabled_;
};
TORCH_MODULE(Normalizer);

}  // namespace ftquad::rl
