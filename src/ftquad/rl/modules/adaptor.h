#pragma once
// The student adaptor phi: the last H observations -> z_hat, a 1-D CNN (RMA's,
// cnn_adaptor.h) or a TCN (tcn_adaptor.h), made by kind from the network spec.
#include <torch/torch.h>

#include <cstdint>
#include <memory>

#include "ftquad/rl/modules/net_spec.h"

namespace ftquad::rl {

// phi: normalised history [B, H, obs_dim] (oldest first) -> z_hat [B, latent]. Both kinds
// start with the same per-step embedding elu(W o + b) of each observation.
class Adaptor : public torch::nn::Module {
 public:
  Adaptor(int64_t obs_dim, int64_t width, int64_t history);
  torch::Tensor forward(const torch::Tensor& history) { return from_embedded(embed(history)); }
  // phi of the windows rows[starts[b]], ..., rows[starts[b] + H - 1] (rows [L, obs_dim],
  // starts [B] int64): equal to forward() on the windows. Both kinds share the work of
  // windows that overlap: the CNN runs its layers once per row, the TCN once per step of
  // each run of overlapping windows that a newest step reads.
  virtual torch::Tensor forward_windows(const torch::Tensor& rows, const torch::Tensor& starts);
  // phi at one step of a rollout, equal to forward(history): `fresh` [B] marks the envs whose
  // history is not the last call's moved on by one step (a reset), nullptr all of them (the
  // first step since the weights or the normaliser changed). The base runs forward(); the
  // TCN keeps its layers' newest outputs per env and computes only the newest step.
  virtual torch::Tensor forward_step(const torch::Tensor& history, const uint8_t* fresh) {
    (void)fresh;
    return forward(history);
  }
  // Whether forward_step reads only the newest step of an env that is not fresh.
  virtual bool reads_newest_step_only() const { return false; }
  torch::Tensor embed(const torch::Tensor& x) { return torch::elu(embed_->forward(x)); }  // [..., obs] -> [..., width]
  // The layers after the embedding: [B, H, width] -> z_hat [B, latent].
  virtual torch::Tensor from_embedded(const torch::Tensor& embedded) = 0;

 protected:
  int64_t history_;

 private:
  torch::nn::Linear embed_{nullptr};
};
std::shared_ptr<Adaptor> make_adaptor(const NetSpec& spec);
// The indices i < n with flags[i] != 0 (an env's reset flags), int64 [k].
torch::Tensor flagged_rows(const uint8_t* flags, int64_t n);

}  // namespace ftquad::rl
