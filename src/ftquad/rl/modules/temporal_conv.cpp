#include "ftquad/rl/modules/temporal_conv.h"

#include <vector>

namespace ftquad::rl {

TemporalConvImpl::TemporalConvImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride)
    : kernel_(kernel), stride_(stride) {
  linear_ = register_module("linear", torch::nn::Linear(in * kernel, out));
}

torch::Tensor TemporalConvImpl::forward_causal(const torch::Tensor& x, int64_t dilation) {
  return taps(torch::constant_pad_nd(x, {0, 0, (kernel_ - 1) * dilation, 0}), dilation, 1);
}

torch::Tensor TemporalConvImpl::taps(const torch::Tensor& x, int64_t dilation, int64_t stride) {
  const int64_t dim = x.dim() - 2;
  const int64_t length = (x.size(dim) - dilation * (kernel_ - 1) - 1) / stride + 1;
  std::vector<torch::Tensor> t;
  for (int64_t k = 0; k < kernel_; ++k)
    t.push_back(x.slice(dim, k * dilation, k * dilation + (length - 1) * stride + 1, stride));
  return linear_->forward(torch::stack(t, -1).flatten(dim + 1));  // [..., T', in, kernel] -> [..., T', in * kernel]
}

}  // namespace ftquad::rl
