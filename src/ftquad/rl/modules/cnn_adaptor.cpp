#include "ftquad/rl/modules/cnn_adaptor.h"

#include <string>

#include "ftquad/common/error.h"

namespace ftquad::rl {

CnnAdaptor::CnnAdaptor(const NetSpec& s) : Adaptor(s.obs_dim, s.embed, s.history) {
  int64_t length = s.history, in = s.embed;
  for (size_t k = 0; k < s.kernels.size(); ++k) {
    length = (length - s.kernels[k]) / s.strides[k] + 1;
    if (length < 1)
      throw InputError("adaptor convolutions shrink a history of " + std::to_string(s.history) + " steps to nothing");
    convs_.push_back(
        register_module("conv" + std::to_string(k), TemporalConv(in, s.channels, s.kernels[k], s.strides[k])));
    in = s.channels;
  }
  out_ = register_module("out", torch::nn::Linear(in * length, s.latent));
  length_ = length;
}

torch::Tensor CnnAdaptor::from_embedded(const torch::Tensor& embedded) {
  auto x = embedded;
  for (auto& conv : convs_) x = torch::elu(conv->forward(x));
  return out_->forward(x.flatten(1));
}

torch::Tensor CnnAdaptor::forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) {
  auto x = embed(rows);  // [L, E]
  int64_t dilation = 1;
  for (auto& conv : convs_) {
    x = torch::elu(conv->forward_dilated(x, dilation));
    dilation *= conv->stride();
  }
  const auto index = (starts.unsqueeze(1) + dilation * torch::arange(length_, torch::kLong)).flatten();
  return out_->forward(x.index_select(0, index).view({starts.size(0), -1}));
}

}  // namespace ftquad::rl
