#pragma once
// RMA's adaptor: per-step MLP embedding, strided 1-D convolutions over time, linear.
#include <vector>

#include "ftquad/rl/modules/adaptor.h"
#include "ftquad/rl/modules/temporal_conv.h"

namespace ftquad::rl {

class CnnAdaptor : public Adaptor {
 public:
  explicit CnnAdaptor(const NetSpec& s);
  torch::Tensor from_embedded(const torch::Tensor& embedded) override;  // [B, H, E]
  // Each convolution runs once over the rows instead of once per window: with strides
  // s_1, s_2, ..., a window's outputs of layer l are every (s_1 ... s_l)-th output of the
  // same convolution over the whole sequence, dilated by s_1 ... s_(l-1), from its first row.
  torch::Tensor forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) override;

 private:
  torch::nn::Linear out_{nullptr};
  std::vector<TemporalConv> convs_;
  int64_t length_;  // steps left after the last convolution
};

}  // namespace ftquad::rl
