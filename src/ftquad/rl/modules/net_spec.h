#pragma once
// The networks' sizes and kinds (the env's dimensions and the config's networks.* keys),
// without LibTorch: the networks are built from it (networks.h), and the deployed student's
// graph is written from it (deploy/control/policy_graph.h).
#include <cstdint>
#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/env/env_config.h"

namespace ftquad::rl {

// phi's two kinds; networks.adaptor.kind's text (cnn, tcn) is read and written here alone.
enum class AdaptorKind { kCnn, kTcn };
AdaptorKind parse_adaptor(const std::string& text);  // InputError naming the key
const char* adaptor_name(AdaptorKind kind);          // cnn, tcn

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

}  // namespace ftquad::rl
