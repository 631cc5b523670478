#include "ftquad/rl/modules/tcn_adaptor.h"

#include <algorithm>
#include <numeric>
#include <string>

namespace ftquad::rl {

namespace {

torch::Tensor causal_pad(const torch::Tensor& x, int64_t kernel) {  // zeros before the oldest step
  return torch::constant_pad_nd(x, {0, 0, kernel - 1, 0});
}

torch::Tensor newest_every(const torch::Tensor& x, int64_t step) {  // every step-th, ending at the newest
  return x.slice(1, (x.size(1) - 1) % step, x.size(1), step);
}

void keep(torch::Tensor& kept, const torch::Tensor& steps, const torch::Tensor& rows, bool all) {
  if (all) kept = steps.contiguous();
  else kept.index_copy_(0, rows, steps);
}

}  // namespace

TcnAdaptor::TcnAdaptor(const NetSpec& s)
    : Adaptor(s.obs_dim, s.channels, s.history),
      first_dilation_(s.dilations[0]),
      dilations_(s.dilations),
      receptive_field_(s.tcn_receptive_field()) {
  const auto& d = s.dilations;
  for (size_t b = 0; b < d.size(); ++b) {
    const int64_t grid = (s.history - 1) / d[b] + 1;  // steps on block b's grid
    const int64_t stride = b + 1 < d.size() ? d[b + 1] / d[b] : grid;
    for (int k = 0; k < 2; ++k)
      convs_.push_back(register_module("conv" + std::to_string(b) + "_" + std::to_string(k),
                                       TemporalConv(s.channels, s.channels, s.tcn_kernel, k == 0 ? 1 : stride)));
    strides_.push_back(stride);
  }
  out_ = register_module("out", torch::nn::Linear(s.channels, s.latent));
}

torch::Tensor TcnAdaptor::from_embedded(const torch::Tensor& embedded) {
  auto x = newest_every(embedded, first_dilation_);  // [B, grid, C]
  for (size_t b = 0; b < strides_.size(); ++b) {
    auto& first = convs_[2 * b];
    auto& second = convs_[2 * b + 1];
    auto y = torch::elu(first->forward(causal_pad(x, first->kernel())));
    y = second->forward(causal_pad(y, second->kernel()).slice(1, (x.size(1) - 1) % strides_[b]));
    x = torch::elu(newest_every(x, strides_[b]) + y);
  }
  return out_->forward(x.select(1, -1));
}

torch::Tensor TcnAdaptor::forward_step(const torch::Tensor& history, const uint8_t* fresh) {
  if (!reads_newest_step_only()) return forward(history);
  const int64_t n = history.size(0);
  if (!fresh || inputs_.empty() || inputs_[0].size(0) != n) return dense(history, torch::arange(n, torch::kLong), true);
  auto x = embed(history.select(1, -1));  // [N, C], the newest step
  for (size_t b = 0; b < dilations_.size(); ++b) {
    const int64_t d = dilations_[b];
    inputs_[b] = torch::cat({inputs_[b].slice(1, 1), x.unsqueeze(1)}, 1);
    const auto y = torch::elu(convs_[2 * b]->forward_newest(inputs_[b], d));
    firsts_[b] = torch::cat({firsts_[b].slice(1, 1), y.unsqueeze(1)}, 1);
    x = torch::elu(x + convs_[2 * b + 1]->forward_newest(firsts_[b], d));
  }
  auto z = out_->forward(x);
  const auto rows = flagged_rows(fresh, n);
  if (rows.numel() > 0) z.index_copy_(0, rows, dense(history.index_select(0, rows), rows, false));
  return z;
}

torch::Tensor TcnAdaptor::forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) {
  if (receptive_field_ > history_) return Adaptor::forward_windows(rows, starts);
  const Slots slots = slot_windows(starts, rows.size(0));
  auto x = embed(rows.index_select(0, slots.rows.flatten()).view({slots.rows.size(0), slots.rows.size(1), -1}));
  for (size_t b = 0; b < dilations_.size(); ++b) {  // x [S, steps, C]: each block's steps end at the slot's end
    const auto y =
        convs_[2 * b + 1]->forward_dilated(torch::elu(convs_[2 * b]->forward_dilated(x, dilations_[b])), dilations_[b]);
    x = torch::elu(x.slice(1, x.size(1) - y.size(1)) + y);
  }
  return out_->forward(x.flatten(0, 1).index_select(0, slots.newest));
}

TcnAdaptor::Slots TcnAdaptor::slot_windows(const torch::Tensor& starts, int64_t num_rows) const {
  const auto s = starts.contiguous();
  const int64_t* start = s.data_ptr<int64_t>();
  const int64_t B = s.numel();
  std::vector<int64_t> order(B);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return start[a] < start[b]; });
  std::vector<int64_t> first, slot(B);  // each slot's first window start; each window's slot
  for (int64_t k = 0; k < B; ++k) {
    const int64_t b = order[k];
    if (k == 0 || start[b] - start[order[k - 1]] >= history_) first.push_back(start[b]);
    slot[b] = static_cast<int64_t>(first.size()) - 1;
  }
  int64_t G = 1;
  for (int64_t b = 0; b < B; ++b) G = std::max(G, start[b] - first[slot[b]] + 1);
  const int64_t S = static_cast<int64_t>(first.size()), width = G - 1 + receptive_field_;
  const int64_t skip = history_ - receptive_field_;  // the window's oldest steps, which no newest step reads
  Slots out{torch::empty({S, width}, torch::kLong), torch::empty({B}, torch::kLong)};
  int64_t* r = out.rows.data_ptr<int64_t>();
  for (int64_t k = 0; k < S; ++k)
    for (int64_t p = 0; p < width; ++p) r[k * width + p] = std::min(first[k] + skip + p, num_rows - 1);
  int64_t* n = out.newest.data_ptr<int64_t>();
  for (int64_t b = 0; b < B; ++b) n[b] = slot[b] * G + start[b] - first[slot[b]];
  return out;
}

torch::Tensor TcnAdaptor::dense(const torch::Tensor& history, const torch::Tensor& rows, bool all) {
  auto x = embed(history);  // [M, H, C]
  if (all) inputs_.assign(dilations_.size(), {}), firsts_.assign(dilations_.size(), {});
  for (size_t b = 0; b < dilations_.size(); ++b) {
    const int64_t d = dilations_[b], kept = (convs_[2 * b]->kernel() - 1) * d + 1;
    const auto y = torch::elu(convs_[2 * b]->forward_causal(x, d));
    keep(inputs_[b], x.slice(1, history_ - kept), rows, all);
    keep(firsts_[b], y.slice(1, history_ - kept), rows, all);
    x = torch::elu(x + convs_[2 * b + 1]->forward_causal(y, d));
  }
  return out_->forward(x.select(1, -1));
}

}  // namespace ftquad::rl
