#pragma once
// The deployable policy as one TorchScript module (policy.ts): its `forward` maps the raw
// observation history [batch, H, obs_dim] (42; 45 with a command, 3 more with the angular
// velocity; oldest first) to the 12 raw actions, normaliser, student phi and pi inside, and
// its attributes carry everything a controller needs (DeployInfo). LibTorch's C++ API
// cannot script C++ modules, so the module is assembled here: the trained tensors become
// its parameters and `forward` is TorchScript source generated from the network spec. It
// loads with torch.jit.load in Python as well.
#include <torch/script.h>

#include <memory>
#include <string>

#include "ftquad/deploy/control/deploy_info.h"
#include "ftquad/rl/checkpoint/checkpoint.h"

namespace ftquad::deploy {

class PolicyRuntime;

// Builds the module of a student policy; a teacher throws InputError (its mu needs
// privileged information a robot does not measure).
torch::jit::Module build_module(const rl::LoadedPolicy& policy);

// checkpoint or policy.pt -> policy.ts, written through a temporary file.
void export_policy(const std::string& checkpoint, const std::string& out);

// checkpoint or policy.pt -> policy.onnx: the same graph (control/policy_graph.h), parameters and
// deployment data (as metadata_props) as ONNX, written by scripts/export_onnx.py with
// Debian's python3-onnx and checked by its checker.
void export_onnx(const std::string& checkpoint, const std::string& out);

// A loaded policy.ts.
class ExportedPolicy {
 public:
  // Throws InputError for a missing file, one that is not an ftquad export, or one whose
  // graph and TorchScript forward disagree.
  explicit ExportedPolicy(const std::string& path);
  ~ExportedPolicy();
  const DeployInfo& info() const { return info_; }
  // history: [H, obs_dim] floats, oldest first -> 12 raw actions, by the export's graph in
  // plain C++ (control/policy_runtime.h): what the controller runs.
  void act(const float* history, float* action);
  // The module's TorchScript forward, batched: [B, H, obs_dim] -> [B, 12].
  torch::Tensor forward(const torch::Tensor& history);

 private:
  torch::jit::Module module_;
  DeployInfo info_;
  std::unique_ptr<PolicyRuntime> runtime_;
};

}  // namespace ftquad::deploy
