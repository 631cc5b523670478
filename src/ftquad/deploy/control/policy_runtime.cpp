#include "ftquad/deploy/control/policy_runtime.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"
#include "ftquad/env/env_config.h"

namespace ftquad::deploy {
namespace {

// A student's largest value is its embedded history (H x channels); a graph that asks for
// far more (concatenations of a value with itself, say) is not one ftquad wrote.
constexpr int64_t kMaxValue = int64_t{1} << 24;

// y[out] = b + W x, with W given transposed: the inner loop runs over contiguous outputs
// and vectorises without reordering any sum.
void affine(const float* __restrict x, int64_t in, const float* __restrict w_t, const float* __restrict b, int64_t out,
            float* __restrict y) {
  std::copy(b, b + out, y);
  for (int64_t i = 0; i < in; ++i) {
    const float xi = x[i];
    const float* w = w_t + i * out;
    for (int64_t j = 0; j < out; ++j) y[j] += w[j] * xi;
  }
}

}  // namespace

PolicyRuntime::PolicyRuntime(const std::vector<Op>& ops, const GraphParams& params, int history, int obs_dim,
                             const std::string& what) {
  std::map<std::string, int> named{{"history", 0}};
  values_.push_back({history, obs_dim, std::vector<float>(static_cast<size_t>(history) * obs_dim)});
  for (size_t k = 0; k < ops.size(); ++k) {
    const Op& op = ops[k];
    const std::string where = what + ", operation " + std::to_string(k) + " (" + op_name(op.kind) + ")";
    auto input = [&](size_t i) {
      if (i >= op.in.size()) throw InputError(where + ": missing input " + std::to_string(i));
      const auto found = named.find(op.in[i]);
      if (found == named.end()) throw InputError(where + ": unknown value '" + op.in[i] + "'");
      return found->second;
    };
    auto named_param = [&](const std::string& name) -> const GraphParam& {
      const auto found = params.find(name);
      if (found == params.end()) throw InputError(where + ": no parameter '" + name + "'");
      return found->second;
    };
    auto param = [&](const std::string& name, const std::vector<int64_t>& shape) -> const std::vector<float>& {
      const GraphParam& p = named_param(name);
      size_t size = 1;
      for (int64_t d : shape) size *= static_cast<size_t>(d);
      if (p.shape != shape || p.data.size() != size)
        throw InputError(where + ": parameter '" + name + "' does not have the shape its input needs");
      return p.data;
    };
    auto transposed = [](const std::vector<float>& w, int64_t rows, int64_t cols) {
      std::vector<float> t(w.size());
      for (int64_t r = 0; r < rows; ++r)
        for (int64_t c = 0; c < cols; ++c) t[c * rows + r] = w[r * cols + c];
      return t;
    };
    auto out_width = [&](const std::string& name) {
      const GraphParam& p = named_param(name);
      if (p.shape.size() != 2) throw InputError(where + ": parameter '" + name + "' is not two-dimensional");
      return p.shape[0];
    };

    Step s;
    s.kind = op.kind;
    s.in0 = input(0);
    const Value x = {values_[s.in0].steps, values_[s.in0].width, {}};
    Value y = x;
    switch (op.kind) {
      case OpKind::kNormalize:
        s.bias = param("obs_mean", {x.width});
        s.scale = param("obs_scale", {x.width});
        break;
      case OpKind::kLinear: {
        const std::string weight = op.param + "_weight";
        y.width = out_width(weight);
        s.weight_t = transposed(param(weight, {y.width, x.width}), y.width, x.width);
        s.bias = param(op.param + "_bias", {y.width});
        break;
      }
      case OpKind::kConv: {
        const std::string weight = op.param + "_weight";
        s.kernel = op.kernel, s.stride = op.stride, s.dilation = op.dilation;
        if (s.kernel < 1 || s.stride < 1 || s.dilation < 1 || s.kernel > x.steps || s.stride > x.steps ||
            s.dilation > x.steps)
          throw InputError(where + ": kernel, stride and dilation must each be 1 to its input's " +
                           std::to_string(x.steps) + " steps");
        y.steps = (x.steps - (s.kernel - 1) * s.dilation - 1) / s.stride + 1;
        if (x.steps < (s.kernel - 1) * s.dilation + 1 || (op.length > 0 && op.length != y.steps))
          throw InputError(where + ": its length does not follow from its input of " + std::to_string(x.steps) +
                           " steps");
        y.width = out_width(weight);
        s.weight_t = transposed(param(weight, {y.width, x.width * s.kernel}), y.width, x.width * s.kernel);
        s.bias = param(op.param + "_bias", {y.width});
        s.taps.resize(static_cast<size_t>(x.width * s.kernel));
        break;
      }
      case OpKind::kCausalPad:
        if (op.pad < 0 || op.pad > history) throw InputError(where + ": a pad outside 0 to the history's length");
        s.pad = op.pad;
        y.steps += op.pad;
        break;
      case OpKind::kAdd:
      case OpKind::kConcat: {
        s.in1 = input(1);
        const Value& x1 = values_[s.in1];
        if (x1.steps != x.steps || (op.kind == OpKind::kAdd && x1.width != x.width))
          throw InputError(where + ": its inputs' shapes do not fit");
        if (op.kind == OpKind::kConcat) y.width += x1.width;
        break;
      }
      case OpKind::kFlatten:
        y = {1, x.steps * x.width, {}};
        break;
      case OpKind::kLastStep:
        y.steps = 1;
        break;
      case OpKind::kElu:
        break;
    }
    if (y.steps * y.width > kMaxValue) throw InputError(where + ": a value of more than 2^24 numbers");
    y.data.assign(static_cast<size_t>(y.steps * y.width), 0.0f);
    s.out = static_cast<int>(values_.size());
    values_.push_back(std::move(y));
    named[op.out] = s.out;
    steps_.push_back(std::move(s));
  }
  const auto found = named.find("actions");
  if (found == named.end() || values_[found->second].steps != 1 || values_[found->second].width != kNumJoints)
    throw InputError(what + ": the graph does not end in 'actions' of " + std::to_string(kNumJoints) + " values");
  actions_ = found->second;
}

void PolicyRuntime::act(const float* history, float* action) {
  std::copy(history, history + values_[0].data.size(), values_[0].data.begin());
  for (Step& s : steps_) run(s);
  const auto& a = values_[actions_].data;
  std::copy(a.begin(), a.end(), action);
}

void PolicyRuntime::run(Step& s) {
  const Value& x = values_[s.in0];
  Value& y = values_[s.out];
  const float* in = x.data.data();
  float* out = y.data.data();
  const int64_t n = static_cast<int64_t>(x.data.size());
  switch (s.kind) {
    case OpKind::kNormalize:
      for (int64_t t = 0; t < x.steps; ++t)
        for (int64_t c = 0; c < x.width; ++c) out[t * x.width + c] = (in[t * x.width + c] - s.bias[c]) / s.scale[c];
      break;
    case OpKind::kLinear:
      for (int64_t t = 0; t < x.steps; ++t)
        affine(in + t * x.width, x.width, s.weight_t.data(), s.bias.data(), y.width, out + t * y.width);
      break;
    case OpKind::kElu:
      for (int64_t i = 0; i < n; ++i) out[i] = in[i] > 0 ? in[i] : std::exp(in[i]) - 1.0f;  // as LibTorch's ELU
      break;
    case OpKind::kConv: {
      float* taps = s.taps.data();
      for (int64_t t = 0; t < y.steps; ++t) {
        for (int64_t k = 0; k < s.kernel; ++k) {
          const float* row = in + (t * s.stride + k * s.dilation) * x.width;
          for (int64_t c = 0; c < x.width; ++c) taps[c * s.kernel + k] = row[c];
        }
        affine(taps, x.width * s.kernel, s.weight_t.data(), s.bias.data(), y.width, out + t * y.width);
      }
      break;
    }
    case OpKind::kCausalPad:
      std::fill(out, out + s.pad * x.width, 0.0f);
      std::copy(in, in + n, out + s.pad * x.width);
      break;
    case OpKind::kAdd: {
      const float* in1 = values_[s.in1].data.data();
      for (int64_t i = 0; i < n; ++i) out[i] = in[i] + in1[i];
      break;
    }
    case OpKind::kFlatten:
      std::copy(in, in + n, out);
      break;
    case OpKind::kLastStep:
      std::copy(in + (x.steps - 1) * x.width, in + n, out);
      break;
    case OpKind::kConcat: {
      const Value& x1 = values_[s.in1];
      for (int64_t t = 0; t < x.steps; ++t) {
        std::copy(in + t * x.width, in + (t + 1) * x.width, out + t * y.width);
        std::copy(x1.data.data() + t * x1.width, x1.data.data() + (t + 1) * x1.width, out + t * y.width + x.width);
      }
      break;
    }
  }
}

}  // namespace ftquad::deploy
