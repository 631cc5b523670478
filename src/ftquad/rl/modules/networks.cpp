#include "ftquad/rl/modules/networks.h"

#include <cmath>

#include "ftquad/common/error.h"
#include "ftquad/rl/modules/mlp.h"

namespace ftquad::rl {

AgentImpl::AgentImpl(const NetSpec& spec) : spec_(spec) {
  obs_norm = register_module("obs_norm", Normalizer(spec.obs_dim, spec.normalize));
  priv_norm = register_module("priv_norm", Normalizer(spec.privileged_dim, spec.normalize));
  mu = register_module("mu", mlp(spec.privileged_dim, spec.encoder, spec.latent));
  phi = register_module("phi", make_adaptor(spec));
  pi = register_module("pi", mlp(spec.obs_dim + spec.latent, spec.policy, spec.action_dim));
  critic = register_module("critic", mlp(spec.obs_dim + spec.privileged_dim, spec.critic, 1));
  log_std = register_parameter("log_std", torch::full({spec.action_dim}, std::log(spec.init_std)));
}

torch::Tensor AgentImpl::blend(const torch::Tensor& z, const torch::Tensor& z_hat, double alpha) {
  if (alpha == 0) return z;
  if (alpha == 1) return z_hat;
  return alpha * z_hat + (1 - alpha) * z;
}

torch::Tensor AgentImpl::act(const torch::Tensor& obs, const torch::Tensor& history, const torch::Tensor& priv,
                             bool student) {
  const auto latent = student ? z_hat(obs_norm->forward(history)) : z(priv_norm->forward(priv));
  return action_mean(obs_norm->forward(obs), latent);
}

const std::vector<std::string>& AgentImpl::all_parts() {
  static const std::vector<std::string> parts = {"obs_norm", "priv_norm", "mu", "phi", "pi", "critic", "log_std"};
  return parts;
}

torch::nn::Module& AgentImpl::part(const std::string& name) {
  if (name == "obs_norm") return *obs_norm;
  if (name == "priv_norm") return *priv_norm;
  if (name == "mu") return *mu;
  if (name == "phi") return *phi;
  if (name == "pi") return *pi;
  if (name == "critic") return *critic;
  throw InputError("no network part named '" + name + "'");
}

void AgentImpl::save_parts(torch::serialize::OutputArchive& archive, const std::vector<std::string>& parts) {
  for (const auto& name : parts) {
    if (name == "log_std") {
      archive.write("log_std", log_std);
      continue;
    }
    torch::serialize::OutputArchive sub;
    part(name).save(sub);
    archive.write(name, sub);
  }
}

namespace {

// A damaged file can hold NaN weights that load without complaint and act as NaN actions.
void require_finite(const std::string& name, const std::vector<torch::Tensor>& tensors) {
  for (const auto& t : tensors)
    if (!torch::isfinite(t).all().item<bool>()) throw InputError("network part '" + name + "' holds non-finite values");
}

}  // namespace

void AgentImpl::load_parts(torch::serialize::InputArchive& archive, const std::vector<std::string>& parts) {
  torch::NoGradGuard no_grad;
  for (const auto& name : parts) {
    try {
      if (name == "log_std") {
        torch::Tensor t;
        archive.read("log_std", t);
        if (!t.sizes().equals(log_std.sizes())) throw InputError("log_std has the wrong size");
        log_std.copy_(t);
        require_finite(name, {log_std});
        continue;
      }
      torch::serialize::InputArchive sub;
      archive.read(name, sub);
      torch::nn::Module& module = part(name);
      module.load(sub);
      require_finite(name, module.parameters());
      require_finite(name, module.buffers());
    } catch (const c10::Error& e) {
      throw InputError("network part '" + name +
                       "' is missing or does not match this architecture: " + e.what_without_backtrace());
    }
  }
}

}  // namespace ftquad::rl
