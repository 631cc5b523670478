#include "ftquad/deploy/control/policy_graph.h"

#include <algorithm>

#include "ftquad/common/error.h"

namespace ftquad::deploy {

const char* op_name(OpKind kind) {
  switch (kind) {
    case OpKind::kNormalize:
      return "normalize";
    case OpKind::kLinear:
      return "linear";
    case OpKind::kElu:
      return "elu";
    case OpKind::kConv:
      return "conv";
    case OpKind::kCausalPad:
      return "causal_pad";
    case OpKind::kAdd:
      return "add";
    case OpKind::kFlatten:
      return "flatten";
    case OpKind::kLastStep:
      return "last_step";
    case OpKind::kConcat:
      return "concat";
  }
  return "?";
}

nlohmann::json graph_json(const std::vector<Op>& ops) {
  nlohmann::json j = nlohmann::json::array();
  for (const Op& op : ops)
    j.push_back({{"kind", op_name(op.kind)},
                 {"out", op.out},
                 {"in", op.in},
                 {"param", op.param},
                 {"kernel", op.kernel},
                 {"stride", op.stride},
                 {"dilation", op.dilation},
                 {"length", op.length},
                 {"pad", op.pad}});
  return j;
}

std::vector<Op> graph_from_json(const nlohmann::json& ops, const std::string& what) {
  static const OpKind kinds[] = {OpKind::kNormalize, OpKind::kLinear,    OpKind::kElu,
                                 OpKind::kConv,      OpKind::kCausalPad, OpKind::kAdd,
                                 OpKind::kFlatten,   OpKind::kLastStep,  OpKind::kConcat};
  if (!ops.is_array()) throw InputError(what + ": the graph is not a list of operations");
  std::vector<Op> g;
  try {
    for (const auto& j : ops) {
      Op op{OpKind::kNormalize, j.at("out").get<std::string>(), j.at("in").get<std::vector<std::string>>(),
            j.at("param").get<std::string>()};
      const std::string kind = j.at("kind").get<std::string>();
      const auto* found =
          std::find_if(std::begin(kinds), std::end(kinds), [&](OpKind k) { return kind == op_name(k); });
      if (found == std::end(kinds)) throw InputError(what + ": unknown operation '" + kind + "'");
      op.kind = *found;
      op.kernel = j.at("kernel").get<int64_t>();
      op.stride = j.at("stride").get<int64_t>();
      op.dilation = j.at("dilation").get<int64_t>();
      op.length = j.at("length").get<int64_t>();
      op.pad = j.at("pad").get<int64_t>();
      g.push_back(std::move(op));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": a malformed graph (" + std::string(e.what()) + ")");
  }
  return g;
}

std::vector<Op> student_graph(const rl::NetSpec& s) {
  std::vector<Op> g;
  auto op = [&g](OpKind kind, const std::string& out, std::vector<std::string> in,
                 const std::string& param = "") -> Op& {
    g.push_back({kind, out, std::move(in), param});
    return g.back();
  };
  const std::string x = s.normalize ? "x" : "history";
  if (s.normalize) op(OpKind::kNormalize, "x", {"history"});
  op(OpKind::kLinear, "h", {x}, "phi_embed");
  op(OpKind::kElu, "h", {"h"});
  if (s.adaptor == rl::AdaptorKind::kCnn) {
    // CnnAdaptor: strided convolutions over the embedded history, flattened, linear.
    int64_t length = s.history;
    for (size_t k = 0; k < s.kernels.size(); ++k) {
      length = (length - s.kernels[k]) / s.strides[k] + 1;
      Op& c = op(OpKind::kConv, "h", {"h"}, "phi_conv" + std::to_string(k) + "_linear");
      c.kernel = s.kernels[k], c.stride = s.strides[k], c.length = length;
      op(OpKind::kElu, "h", {"h"});
    }
    op(OpKind::kFlatten, "h", {"h"});
    op(OpKind::kLinear, "z", {"h"}, "phi_out");
  } else {
    // TcnAdaptor over the whole history (the same numbers as its newest-steps-only form):
    // residual blocks of two causal dilated convolutions.
    for (size_t b = 0; b < s.dilations.size(); ++b) {
      const int64_t span = (s.tcn_kernel - 1) * s.dilations[b] + 1;
      std::string y = "h";
      for (int k = 0; k < 2; ++k) {
        op(OpKind::kCausalPad, "y", {y}).pad = span - 1;
        Op& c = op(OpKind::kConv, "y", {"y"}, "phi_conv" + std::to_string(b) + "_" + std::to_string(k) + "_linear");
        c.kernel = s.tcn_kernel, c.dilation = s.dilations[b], c.length = s.history;
        if (k == 0) op(OpKind::kElu, "y", {"y"});
        y = "y";
      }
      op(OpKind::kAdd, "h", {"h", "y"});
      op(OpKind::kElu, "h", {"h"});
    }
    op(OpKind::kLastStep, "h", {"h"});
    op(OpKind::kLinear, "z", {"h"}, "phi_out");
  }
  // pi on [o_t, z_hat]: Linear at even Sequential indices, ELU between.
  op(OpKind::kLastStep, "o", {x});
  op(OpKind::kConcat, "a", {"o", "z"});
  const size_t layers = s.policy.size() + 1;
  for (size_t l = 0; l < layers; ++l) {
    op(OpKind::kLinear, l + 1 < layers ? "a" : "actions", {"a"}, "pi_" + std::to_string(2 * l));
    if (l + 1 < layers) op(OpKind::kElu, "a", {"a"});
  }
  return g;
}

}  // namespace ftquad::deploy
