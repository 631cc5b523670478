#pragma once
// The deployed student (normaliser, phi, pi) as one list of operations on named values,
// written from the network spec: the single description that both exports (TorchScript and
// ONNX) are generated from, so a change to a network reaches both or neither. Parameters are
// named as the exported module's: <param>_weight and <param>_bias of phi's and pi's layers,
// obs_mean and obs_var of the observation normaliser.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ftquad/rl/modules/net_spec.h"

namespace ftquad::deploy {

enum class OpKind {
  kNormalize,  // (in - obs_mean) / (sqrt(obs_var) + 0.01)
  kLinear,     // in @ <param>_weight^T + <param>_bias, over the last axis
  kElu,
  kConv,       // [B, T, C] -> [B, length, out]: a 1-D convolution whose tap k of step t reads step
               // t * stride + k * dilation; <param>_weight [out, C * kernel] (index c * kernel + k), <param>_bias
  kCausalPad,  // `pad` zero steps before the oldest of [B, T, C]
  kAdd,        // in[0] + in[1]
  kFlatten,    // [B, ...] -> [B, -1]
  kLastStep,   // [B, T, C] -> [B, C], the newest step
  kConcat,     // in[0] and in[1] along the last axis
};
const char* op_name(OpKind kind);

struct Op {
  OpKind kind;
  std::string out;
  std::vector<std::string> in;
  std::string param;  // kLinear, kConv
  int64_t kernel = 0, stride = 1, dilation = 1, length = 0, pad = 0;
};

// From the input "history" [B, H, 42] to the output "actions" [B, 12].
std::vector<Op> student_graph(const rl::NetSpec& s);

// The operations as JSON (one object per operation, the field names of Op), as the ONNX
// writer and the export's `graph` attribute carry them, and back: a malformed list or an
// unknown operation throws InputError naming `what`.
nlohmann::json graph_json(const std::vector<Op>& ops);
std::vector<Op> graph_from_json(const nlohmann::json& ops, const std::string& what);

}  // namespace ftquad::deploy
