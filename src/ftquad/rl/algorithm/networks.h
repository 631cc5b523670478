#pragma once
// The networks of the paper (RMA's architecture): teacher encoder mu (privileged
// information -> z), student adaptor phi (last H observations -> z_hat, a 1-D CNN or a
// TCN), policy pi ([o_t, latent] -> mean joint targets, learned log-std) and an asymmetric
// critic ([o_t, privileged information] -> value). Inputs pass through running normalisers
// that travel with the networks into checkpoints and the deployable policy.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/env/env_config.h"
#include "ftquad/rl/algorithm/method.h"

namespace ftquad::rl {

// phi's two kinds; networks.adaptor.kind's text (cnn, tcn) is read and written here alone.

struct NetSpec {
  // The input and output sizes are the env's (from_config); set by hand only for toy tasks.
  // networks.* (defaults: configs/defaults.yaml).
  int64_t obs_dim = kObsDim, privileged_dim = 0, action_dim = kNumJoints, history = 0, latent{};
  std::vector<int64_t> encoder, policy, critic;
  double init_std{};
  bool normalize{};
  AdaptorKind adaptor{};
  int64_t embed{}, channels{};
  std::vector<int64_t> kernels, strides;  // cnn: one conv per entry
  int64_t tcn_kernel{};
  std::vector<int64_t> dilations;  // tcn: one residual block per entry

  // Sizes from `env` (its observation, privileged input, actions and history H), the
  // networks from cfg's networks.* keys.
  static NetSpec from_config(const Config& cfg, const EnvSpec& env);
  // Steps the TCN's z_hat reads: 1 + 2 (kernel - 1) (d_1 + d_2 + ...).
  int64_t tcn_receptive_field() const;
  // One line naming every size; two agents load each other's weights iff their lines match.
  std::string describe() const;
};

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

// ELU MLP with linear output.
torch::nn::Sequential mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out);

class AgentImpl : public torch::nn::Module {
 public:
  explicit AgentImpl(const NetSpec& spec);
  const NetSpec& spec() const { return spec_; }

  torch::Tensor z(const torch::Tensor& priv_n) { return mu->forward(priv_n); }
  torch::Tensor z_hat(const torch::Tensor& history_n) { return phi->forward(history_n); }
  // alpha z_hat + (1 - alpha) z; alpha = 0 leaves phi out of the graph entirely.
  static torch::Tensor blend(const torch::Tensor& z, const torch::Tensor& z_hat, double alpha);
  torch::Tensor action_mean(const torch::Tensor& obs_n, const torch::Tensor& latent) {
    return pi->forward(torch::cat({obs_n, latent}, -1));
  }
  torch::Tensor value(const torch::Tensor& obs_n, const torch::Tensor& priv_n) {
    return critic->forward(torch::cat({obs_n, priv_n}, -1)).squeeze(-1);
  }
  torch::Tensor std() const { return log_std.exp(); }

  // The deployable policy's action: pi(z_hat) with the student, pi(z) with the teacher;
  // raw inputs, normalised here. `priv` may be undefined for the student.
  torch::Tensor act(const torch::Tensor& obs, const torch::Tensor& history, const torch::Tensor& priv, bool student);

  // phi's parameters, for SS phase 2's optimiser that trains it alone.
  std::vector<torch::Tensor> adaptor_parameters() { return phi->parameters(); }

  // Writes / reads the named parts ("obs_norm", "priv_norm", "mu", "phi", "pi", "critic",
  // "log_std"); a missing part or a shape mismatch throws InputError naming it.
  void save_parts(torch::serialize::OutputArchive& archive, const std::vector<std::string>& parts);
  void load_parts(torch::serialize::InputArchive& archive, const std::vector<std::string>& parts);
  static const std::vector<std::string>& all_parts();

  Normalizer obs_norm{nullptr}, priv_norm{nullptr};
  torch::nn::Sequential mu{nullptr}, pi{nullptr}, critic{nullptr};
  std::shared_ptr<Adaptor> phi;
  torch::Tensor log_std;

 private:
  torch::nn::Module& part(const std::string& name);
  NetSpec spec_;
};
TORCH_MODULE(Agent);

}  // namespace ftquad::rl
