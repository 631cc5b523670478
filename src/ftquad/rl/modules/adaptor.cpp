#include "ftquad/rl/modules/adaptor.h"

#include <vector>

#include "ftquad/rl/modules/cnn_adaptor.h"
#include "ftquad/rl/modules/tcn_adaptor.h"

namespace ftquad::rl {

Adaptor::Adaptor(int64_t obs_dim, int64_t width, int64_t history) : history_(history) {
  embed_ = register_module("embed", torch::nn::Linear(obs_dim, width));
}

// The windows are gathered from the rows before the embedding: gathering embedded rows
// instead would share the embedding's work, but the gather's backward (index_add) made the
// TCN's update slower on CPU (bench learn: 9.2k against 19.8k samples/s window by window).
torch::Tensor Adaptor::forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) {
  const auto index = (starts.unsqueeze(1) + torch::arange(history_, torch::kLong)).flatten();
  return forward(rows.index_select(0, index).view({starts.size(0), history_, rows.size(1)}));
}

torch::Tensor flagged_rows(const uint8_t* flags, int64_t n) {
  std::vector<int64_t> rows;
  for (int64_t i = 0; i < n; ++i)
    if (flags[i]) rows.push_back(i);
  return torch::tensor(rows, torch::kLong);
}

std::shared_ptr<Adaptor> make_adaptor(const NetSpec& spec) {
  if (spec.adaptor == AdaptorKind::kTcn) return std::make_shared<TcnAdaptor>(spec);
  return std::make_shared<CnnAdaptor>(spec);
}

}  // namespace ftquad::rl
