#pragma once
// Temporal convolutional network (Bai et al. 2018): residual blocks of two dilated causal
// convolutions; z_hat is read from the newest step, whose receptive field spans the history.
// Only the steps that reach the newest one are computed: with each dilation dividing the
// next, block b reads every d_b-th step ending at the newest, on which grid its dilated
// convolutions are plain ones, and its second convolution strides to the next block's grid.
// Exact, and ~3x fewer steps than the full sequences for dilations 1, 2, 4, 8.
#include <vector>

#include "ftquad/rl/modules/adaptor.h"
#include "ftquad/rl/modules/temporal_conv.h"

namespace ftquad::rl {

class TcnAdaptor : public Adaptor {
 public:
  explicit TcnAdaptor(const NetSpec& s);
  torch::Tensor from_embedded(const torch::Tensor& embedded) override;
  // Per env, each block keeps its input's and its first convolution's newest
  // (kernel - 1) d_b + 1 steps, which is all its newest output reads; a step then computes
  // one step per layer. Exact while the receptive field fits in the window (what the newest
  // output reads was computed, when it was newest, from all it depends on); otherwise, and
  // for fresh envs, the dense window.
  bool reads_newest_step_only() const override { return receptive_field_ <= history_; }
  torch::Tensor forward_step(const torch::Tensor& history, const uint8_t* fresh) override;
  // With the receptive field inside the window, no newest step reads the causal padding, so
  // windows that overlap share their rows' work: each run of overlapping windows (an env's
  // steps between resets) becomes a slot of its rows, and each block's dilated convolutions
  // run once over the slots (valid, no padding; output p belongs to the row of its last tap),
  // from the first step that a newest one reads. Otherwise z_hat depends on where its window
  // starts: window by window.
  torch::Tensor forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) override;

 private:
  // Runs of overlapping windows, each padded to the longest run of G windows: rows [S,
  // G - 1 + receptive field] (row indices, from the first that the run's first newest step
  // reads; past the rows' end, the last row), newest [B] (window b's newest step in the
  // slots' last G steps, slot-major).
  struct Slots {
    torch::Tensor rows, newest;
  };
  Slots slot_windows(const torch::Tensor& starts, int64_t num_rows) const;
  // The whole window of `history` [M, H, obs] step by step, for envs `rows` of forward_step's
  // kept steps (all of them anew when `all`): z_hat [M, latent].
  torch::Tensor dense(const torch::Tensor& history, const torch::Tensor& rows, bool all);

  int64_t first_dilation_;
  std::vector<int64_t> dilations_;
  int64_t receptive_field_;
  std::vector<int64_t> strides_;  // block b's second convolution, in its grid's steps
  torch::nn::Linear out_{nullptr};
  std::vector<TemporalConv> convs_;
  // forward_step's newest steps per env and block: the block's input, its first convolution's
  // output, each [N, (kernel - 1) d_b + 1, C].
  std::vector<torch::Tensor> inputs_, firsts_;
};

}  // namespace ftquad::rl
