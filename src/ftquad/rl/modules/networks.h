#pragma once
// The networks of the paper (RMA's architecture) as one agent: teacher encoder mu
// (privileged information -> z), student adaptor phi (last H observations -> z_hat, a 1-D
// CNN or a TCN: adaptor.h), policy pi ([o_t, latent] -> mean joint targets, learned log-std)
// and an asymmetric critic ([o_t, privileged information] -> value), the MLPs of mlp.h.
// Inputs pass through running normalisers (normalizer.h) that travel with the networks into
// checkpoints and the deployable policy. One file per model, as rsl_rl's modules.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "ftquad/rl/modules/adaptor.h"
#include "ftquad/rl/modules/net_spec.h"
#include "ftquad/rl/modules/normalizer.h"

namespace ftquad::rl {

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
