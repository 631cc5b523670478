#pragma once
// The adaptors' layer: a 1-D convolution over time on [B, T, C] inputs, done as one matrix
// product over the stacked windows: LibTorch's CPU conv1d works sample by sample in its
// backward pass, and unfold's (as_strided) backward is slow too; strided slices stack and
// back-propagate cheaply.
#include <torch/torch.h>

namespace ftquad::rl {

class TemporalConvImpl : public torch::nn::Module {
 public:
  TemporalConvImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride);
  int64_t kernel() const { return kernel_; }
  int64_t stride() const { return stride_; }
  // [..., T, in] -> [..., (T - kernel) / stride + 1, out]
  torch::Tensor forward(const torch::Tensor& x) { return taps(x, 1, stride_); }
  // The same convolution at every step of [..., L, in] whose steps lie `dilation` apart:
  // output p reads inputs p, p + dilation, ..., p + (kernel - 1) dilation.
  torch::Tensor forward_dilated(const torch::Tensor& x, int64_t dilation) { return taps(x, dilation, 1); }
  // At every step of [B, T, in], taps `dilation` apart, zeros before the oldest step: [B, T, out].
  torch::Tensor forward_causal(const torch::Tensor& x, int64_t dilation);
  // At the newest step alone of [B, (kernel - 1) dilation + 1, in]: [B, out].
  torch::Tensor forward_newest(const torch::Tensor& window, int64_t dilation) {
    return taps(window, dilation, 1).select(1, 0);
  }

 private:
  // Output step t's tap k reads input step t * stride + k * dilation of the time dimension,
  // the one before the channels.
  torch::Tensor taps(const torch::Tensor& x, int64_t dilation, int64_t stride);

  int64_t kernel_, stride_;
  torch::nn::Linear linear_{nullptr};
};
TORCH_MODULE(TemporalConv);

}  // namespace ftquad::rl
