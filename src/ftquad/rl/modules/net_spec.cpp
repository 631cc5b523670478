#include "ftquad/rl/modules/net_spec.h"

#include <sstream>

#include "ftquad/common/error.h"

namespace ftquad::rl {

namespace {

std::vector<int64_t> sizes(const Config& cfg, const std::string& key) {
  std::vector<int64_t> out;
  for (double v : cfg.nums(key)) {
    if (v < 1 || v != static_cast<int64_t>(v)) throw InputError("'" + key + "' must hold positive whole numbers");
    out.push_back(static_cast<int64_t>(v));
  }
  return out;
}

std::string join(const std::vector<int64_t>& v) {
  std::string s;
  for (size_t k = 0; k < v.size(); ++k) s += (k ? "," : "") + std::to_string(v[k]);
  return s;
}

}  // namespace

AdaptorKind parse_adaptor(const std::string& text) {
  if (text == "cnn") return AdaptorKind::kCnn;
  if (text == "tcn") return AdaptorKind::kTcn;
  throw InputError("'networks.adaptor.kind' must be cnn or tcn, got '" + text + "'");
}

const char* adaptor_name(AdaptorKind kind) { return kind == AdaptorKind::kCnn ? "cnn" : "tcn"; }

NetSpec NetSpec::from_config(const Config& cfg, const EnvSpec& env) {
  NetSpec s;
  s.obs_dim = ::ftquad::obs_dim(env.task.commands, env.obs);
  s.privileged_dim = ::ftquad::privileged_dim(env.terrain.num_points(), env.task.commands);
  s.history = env.task.history;
  std::string adaptor;
  cfg.read("networks", {{"latent", s.latent},
                        {"init_std", s.init_std},
                        {"normalize", s.normalize},
                        {"adaptor.kind", adaptor},
                        {"adaptor.embed", s.embed},
                        {"adaptor.channels", s.channels},
                        {"adaptor.tcn.kernel", s.tcn_kernel}});
  if (s.latent < 1) throw InputError("'networks.latent' must be at least 1");
  s.encoder = sizes(cfg, "networks.encoder");
  s.policy = sizes(cfg, "networks.policy");
  s.critic = sizes(cfg, "networks.critic");
  if (s.init_std <= 0) throw InputError("'networks.init_std' must be positive");
  s.adaptor = parse_adaptor(adaptor);
  s.kernels = sizes(cfg, "networks.adaptor.cnn.kernels");
  s.strides = sizes(cfg, "networks.adaptor.cnn.strides");
  if (s.kernels.size() != s.strides.size())
    throw InputError("'networks.adaptor.cnn.kernels' and '.strides' must have the same length");
  s.dilations = sizes(cfg, "networks.adaptor.tcn.dilations");
  if (s.embed < 1 || s.channels < 1 || s.tcn_kernel < 1)
    throw InputError("adaptor embed, channels and kernel must be at least 1");
  if (s.adaptor == AdaptorKind::kTcn) {
    if (s.dilations.empty()) throw InputError("'networks.adaptor.tcn.dilations' needs at least one block");
    for (size_t b = 1; b < s.dilations.size(); ++b)
      if (s.dilations[b] % s.dilations[b - 1] != 0)
        throw InputError("'networks.adaptor.tcn.dilations' must each divide the next (e.g. [1, 2, 4, 8])");
  }
  return s;
}

int64_t NetSpec::tcn_receptive_field() const {
  int64_t field = 1;
  for (int64_t d : dilations) field += 2 * (tcn_kernel - 1) * d;
  return field;
}

std::string NetSpec::describe() const {
  std::ostringstream o;
  o << "obs=" << obs_dim << " privileged=" << privileged_dim << " actions=" << action_dim << " history=" << history
    << " latent=" << latent << " encoder=" << join(encoder) << " policy=" << join(policy) << " critic=" << join(critic)
    << " adaptor=" << adaptor_name(adaptor);
  if (adaptor == AdaptorKind::kCnn)
    o << " embed=" << embed << " channels=" << channels << " kernels=" << join(kernels) << " strides=" << join(strides);
  else o << " channels=" << channels << " kernel=" << tcn_kernel << " dilations=" << join(dilations);
  return o.str();
}

}  // namespace ftquad::rl
